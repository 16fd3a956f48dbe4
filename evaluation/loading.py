"""A checkpoint and its policy, loaded the one way every evaluation (``play.py``, ``scripts/``) loads them.

    loaded = load(resolve_checkpoint(run=None, checkpoint="checkpoints/anymal_d_arm_cpu/model.pt"))
    loaded.policy(obs)                      # the deterministic actions
    env = make_env(loaded.cfg, 4, "cpu", loaded.iteration)   # evaluation.environment

The config is the run's saved one when it sits next to the checkpoint (``multicritic_ppo.runs``), else the
task's; the checkpoint's iteration sets the curricula (a student's counts on from its teacher's).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from cfg import ConfigError

if TYPE_CHECKING:
    from envs.tasks import TaskCfg
    from multicritic_ppo import Runner

SHIPPED = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "checkpoints")
DEFAULT_CHECKPOINT = os.path.join(SHIPPED, "anymal_d_arm_cpu", "model.pt")  # the walk-and-reach teacher
DEFAULT_LEGS = os.path.join(SHIPPED, "anymal_d_arm_walk_cpu", "model.pt")  # the decoupled baseline's legs
DEFAULT_STUDENT = os.path.join(SHIPPED, "anymal_d_arm_cpu_student", "model.pt")  # the teacher's distilled student


@dataclass(frozen=True)
class Loaded:
    """A loaded checkpoint: its task and config, its deterministic policy and the runner (for exports)."""

    checkpoint: str
    task: str
    cfg: TaskCfg
    policy: Callable
    runner: Runner
    iteration: int  # where its curricula stand

    @property
    def folder(self) -> str:
        return os.path.dirname(os.path.abspath(self.checkpoint))

    def describe(self) -> str:
        return f"{self.checkpoint} (task {self.task}, {iteration_text(self.runner, self.iteration)})"


def resolve_checkpoint(run: str | None = None, checkpoint: str | None = None) -> str:
    """The latest checkpoint of ``run``, else ``checkpoint``, else the shipped default."""
    from multicritic_ppo.runs import latest_checkpoint

    if run:
        return latest_checkpoint(run)
    if checkpoint:
        return checkpoint
    if not os.path.exists(DEFAULT_CHECKPOINT):
        raise FileNotFoundError(f"no checkpoint given and the shipped default {DEFAULT_CHECKPOINT} is missing; "
                                "pass --run or --checkpoint")
    return DEFAULT_CHECKPOINT


def load_config(task: str, checkpoint_dir: str, overrides, checkpoint: str | None = None):
    """The run's saved config when it sits next to the checkpoint (same networks; that of the sitting that
    trained ``checkpoint``, default the latest: ``multicritic_ppo.runs.run_config``), else the task's."""
    from cfg import TASKS
    from envs.tasks import load_task, task_from_dict
    from multicritic_ppo.runs import read_run_config

    saved = read_run_config(checkpoint_dir, checkpoint)
    if saved is None:
        return load_task(task, overrides)
    TASKS.get(task)  # a clear error for an unknown task
    return task_from_dict(saved, overrides)


def checkpoint_info(path: str) -> tuple[str | None, int, str]:
    """(task, iteration, mode) of a checkpoint, from its metadata: the iteration whose curricula it was trained at
    last (its completed iterations; a student's count on from its teacher's) and its mode, ``rl`` (a PPO actor)
    or ``distillation`` (a student)."""
    from multicritic_ppo.runner import curriculum_iteration, read_checkpoint

    loaded = read_checkpoint(path)
    meta = loaded.get("meta") or {}
    return meta.get("task"), curriculum_iteration(loaded), meta.get("mode", "rl")


def load_policy(task: str, task_cfg, checkpoint: str, device: str = "cpu", allow_other_task: bool = False):
    """(policy, runner, iteration): the deterministic policy of the checkpoint -- a PPO actor, or a distilled
    student -- and its runner, for exports."""
    from envs import RslRlVecEnv
    from multicritic_ppo import Runner, to_rsl_rl, to_rsl_rl_distillation

    from .environment import make_env

    _, iteration, mode = checkpoint_info(checkpoint)
    env = RslRlVecEnv(make_env(task_cfg, 1, device, iteration))
    make_cfg = to_rsl_rl_distillation if mode == "distillation" else to_rsl_rl
    runner = Runner(env, make_cfg(task_cfg.train), log_dir=None, device=device, meta={"task": task, "mode": mode})
    # the policy needs the actor (with its normaliser) only: shipped checkpoints carry no optimizer state
    models = {"student": True, "teacher": True} if mode == "distillation" else {"actor": True, "critic": True}
    runner.load(checkpoint, load_cfg={**models, "iteration": True}, allow_other_task=allow_other_task)
    return runner.get_inference_policy(device), runner, iteration


def load(checkpoint: str, task: str | None = None, overrides=(), device: str = "cpu",
         allow_other_task: bool = False) -> Loaded:
    """The checkpoint with its config (``overrides`` on top) and policy; ``task`` defaults to the one it was
    trained on. A checkpoint naming no task, or a bad config, is a ConfigError."""
    task = task or checkpoint_info(checkpoint)[0]
    if task is None:
        raise ConfigError(f"{checkpoint} names no task; pass --task")
    task_cfg = load_config(task, os.path.dirname(os.path.abspath(checkpoint)), list(overrides), checkpoint)
    policy, runner, iteration = load_policy(task, task_cfg, checkpoint, device, allow_other_task)
    return Loaded(checkpoint, task, task_cfg, policy, runner, iteration)


def iteration_text(runner, iteration: int) -> str:
    """"iteration N" of a loaded policy: its own iterations, and for a student where its curricula stand (its
    teacher's iterations plus its own, the iteration its evaluation env is set to)."""
    offset = runner.curriculum_offset
    own = f"iteration {iteration - offset}"
    return f"{own}, curricula at {iteration} = its teacher's {offset} + its own" if offset else own


def check_legs(path: str) -> tuple[str, int]:
    """(task, iteration) of the decoupled baseline's legs checkpoint, which must be a legs-only policy (trained
    with env.actions.hold_arm): else a one-line error."""
    legs_task, legs_iteration, _ = checkpoint_info(path)
    trained = load_config(legs_task, os.path.dirname(os.path.abspath(path)), [], path)
    if not trained.env.actions.hold_arm:
        sys.exit(f"error: --legs {path} (task {legs_task}) was not trained with env.actions.hold_arm: "
                 "the decoupled baseline needs a legs-only policy (e.g. the task anymal_d_arm_walk_cpu)")
    return legs_task, legs_iteration
