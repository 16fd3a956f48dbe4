"""PPO update time: multi-critic (3 critics, separate and batched) vs single-critic, same batch
(docs/design.md, "Performance protocol").

One update = compute_returns + 8 epochs x 4 mini-batches on a filled rollout of N envs x T steps with the
task's observation sizes (155 + 32), 18 actions, [512, 256, 128] networks, ELU, observation normalisation.
The variants are timed in turn (interleaved) on identical synthetic rollouts; medians over --repeats,
and the ratio to the single-critic update.

    python benchmarks/ppo_update.py --batches 256x24 4096x24 --repeats 3
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import torch  # noqa: E402
from rsl_rl.algorithms import PPO  # noqa: E402
from rsl_rl.models import MLPModel  # noqa: E402
from rsl_rl.storage import RolloutStorage  # noqa: E402
from tensordict import TensorDict  # noqa: E402

from multicritic_ppo import MultiCriticModel, MultiCriticPPO, MultiCriticRolloutStorage  # noqa: E402

HIDDEN = [512, 256, 128]
GAUSS = {"class_name": "GaussianDistribution", "init_std": 1.0, "std_type": "scalar"}
GROUPS = {"actor": ["policy", "privileged"], "critic": ["policy", "privileged"]}
G, ACT = 3, 18


def observations(n: int) -> TensorDict:
    return TensorDict({"policy": torch.randn(n, 155), "privileged": torch.randn(n, 32)}, batch_size=[n])


def make(variant: str, n: int, t: int):
    obs = observations(n)
    actor = MLPModel(obs, GROUPS, "actor", ACT, HIDDEN, "elu", True, distribution_cfg=GAUSS)
    kw = dict(num_learning_epochs=8, num_mini_batches=4, learning_rate=3e-4, entropy_coef=0.002)
    if variant == "single":
        critic = MLPModel(obs, GROUPS, "critic", 1, HIDDEN, "elu", True)
        return PPO(actor, critic, RolloutStorage("rl", n, t, obs, [ACT]), **kw)
    critic = MultiCriticModel(obs, GROUPS, "critic", 1, HIDDEN, "elu", True, num_critics=G,
                              batched=variant == "batched")
    return MultiCriticPPO(actor, critic, MultiCriticRolloutStorage(n, t, obs, [ACT], G),
                          group_names=["loco", "mani", "cs"], **kw)


def fill(alg, n: int, t: int, seed: int) -> TensorDict:
    g = torch.Generator().manual_seed(seed)
    with torch.inference_mode():
        for _ in range(t):
            obs = TensorDict({"policy": torch.randn(n, 155, generator=g), "privileged": torch.randn(n, 32, generator=g)},
                             batch_size=[n])
            alg.act(obs)
            groups = torch.randn(n, G, generator=g)
            dones = torch.rand(n, generator=g) < 0.01
            alg.process_env_step(obs, groups.sum(1), dones,
                                 {"reward_groups": groups, "time_outs": (dones & (torch.rand(n, generator=g) < 0.5)).float()})
        alg.compute_returns(obs)
    return obs


def time_update(alg, n: int, t: int, seed: int) -> float:
    fill(alg, n, t, seed)
    start = time.perf_counter()
    alg.update()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--batches", nargs="+", default=["256x24", "4096x24"], help="N x T")
    parser.add_argument("--variants", nargs="+", default=["single", "multi", "batched"])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"# torch {torch.__version__}, {torch.get_num_threads()} threads; 8 epochs x 4 mini-batches; medians of "
          f"{args.repeats}")
    print(f"{'batch':>9} {'variant':>8} {'update [s]':>11} {'vs single':>10}")
    for spec in args.batches:
        n, t = (int(x) for x in spec.lower().split("x"))
        algs = {v: make(v, n, t) for v in args.variants}
        times = {v: [] for v in args.variants}
        for r in range(args.repeats):
            for v, alg in algs.items():
                times[v].append(time_update(alg, n, t, seed=r))
        base = statistics.median(times["single"]) if "single" in times else None
        for v in args.variants:
            med = statistics.median(times[v])
            ratio = f"{med / base:>9.2f}x" if base else ""
            print(f"{spec:>9} {v:>8} {med:>11.3f} {ratio}", flush=True)


if __name__ == "__main__":
    main()
