"""Guards on the rsl-rl methods this package overrides, mirrors or relies on (rsl-rl-lib 6.1.0).

``multicritic_ppo`` subclasses rsl-rl and keeps its own code to what differs (see the docstrings of
``multicritic_ppo/ppo.py`` and ``runner.py``). Each method below is either replaced by a method of ours
that must stay in step with it, or called by us under assumptions about its body. When rsl-rl changes one
of them, its source hash changes and this test names it and what to re-check; after the review, put the
new hash here (the behavioural tests -- one group == stock PPO, the per-critic losses, the runner round
trip -- must pass too).
"""

import hashlib
import inspect
import re
from importlib import metadata
from pathlib import Path

from rsl_rl.algorithms import PPO
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.storage import RolloutStorage

ROOT = Path(__file__).resolve().parents[2]

# method: (sha256 prefix of its source in rsl-rl-lib 6.1.0, what of ours depends on it)
UPSTREAM = {
    PPO.update: ("c10e3412f36265f7", "MultiCriticPPO.update calls it: one critic forward per mini-batch on "
                 "batch.observations, the value term value_loss_coef * mean over (B, G), storage.mini_batch_generator"),
    PPO.process_env_step: ("a9d433ad34389bf9", "MultiCriticPPO.process_env_step replaces it (time-out bootstrap, "
                           "transition fields, the step_dict the logger sums)"),
    PPO.compute_returns: ("945a3ec78abdcf61", "MultiCriticPPO.compute_returns replaces it (GAE per group)"),
    PPO.construct_algorithm: ("645adf078ebde8fa", "MultiCriticPPO.construct_algorithm calls it with num_critics and "
                              "group_names in the config; __init__ swaps the storage it builds"),
    PPO.__init__: ("6cc902cebf03bdf4", "MultiCriticPPO.__init__ (value_loss_coef scaled by G, storage, transition)"),
    OnPolicyRunner.learn: ("5da964521c6e198c", "Runner.learn wraps it: iteration callbacks after the update, "
                           "start at current_learning_iteration + 1, checkpoints model_<it>.pt"),
    OnPolicyRunner.save: ("d07497734ce891d0", "Runner.save replaces it (atomic, metadata, 'iterations')"),
    OnPolicyRunner.load: ("b8267f0d9c5d35bf", "Runner.load replaces it (metadata check, iteration count)"),
    OnPolicyRunner._configure_multi_gpu: ("57541732f64c4bb2", "Runner._configure_multi_gpu extends it to CPUs (gloo)"),
    RolloutStorage.mini_batch_generator: ("05a49e475c68457c", "MultiCriticRolloutStorage wraps it (current_batch)"),
    RolloutStorage.add_transition: ("0d363337aa552de9", "MultiCriticRolloutStorage.add_transition extends it"),
}


def source_hash(method) -> str:
    return hashlib.sha256(inspect.getsource(method).encode()).hexdigest()[:16]


def test_upstream_methods_are_those_reviewed():
    changed = [f"{m.__qualname__} (now {source_hash(m)}): {why}" for m, (sha, why) in UPSTREAM.items()
               if source_hash(m) != sha]
    assert not changed, "rsl-rl changed methods multicritic_ppo depends on; review:\n  " + "\n  ".join(changed)


def test_installed_rsl_rl_is_the_pinned_release():
    pin = re.search(r'"rsl-rl-lib==([^"]+)"', (ROOT / "setup.py").read_text()).group(1)
    constraint = re.search(r"^rsl-rl-lib==(\S+)$", (ROOT / "constraints.txt").read_text(), re.M).group(1)
    assert pin == constraint == metadata.version("rsl-rl-lib")
