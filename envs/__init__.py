"""The batched loco-manipulation environment and its adapters (docs/design.md, "Data flow").

    import envs
    env = envs.make("anymal_d_arm_stand", num_envs=64)           # rsl-rl VecEnv
    env = gymnasium.make("AnymalDArmStand-v0")                   # one env, a gymnasium Env
    venv = gymnasium.make_vec("AnymalDArmStand-v0", num_envs=64)  # gymnasium VectorEnv
"""

from __future__ import annotations

from collections.abc import Sequence

from cfg import TASKS

from .env import LocoManipEnv
from .gym_env import LocoManipGymEnv, LocoManipVectorEnv, register_tasks
from .tasks import TaskCfg, load_task, task_from_dict
from .vec_env import RslRlVecEnv


def make(task: str, num_envs: int | None = None, device: str = "cpu", overrides: Sequence[str] = ()) -> RslRlVecEnv:
    """The rsl-rl ``VecEnv`` of a registered task, with dotted overrides of its ``env`` section."""
    extra = [] if num_envs is None else [f"env.sim.num_envs={int(num_envs)}"]
    cfg = load_task(task, [*overrides, *extra])
    return RslRlVecEnv(LocoManipEnv(cfg.env, device=device))


register_tasks(TASKS)

__all__ = ["LocoManipEnv", "LocoManipGymEnv", "LocoManipVectorEnv", "RslRlVecEnv", "TaskCfg", "load_task", "make", "task_from_dict"]
