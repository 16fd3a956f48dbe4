"""Tasks: the typed schema of a task file and loading a registered task or a saved run's config
(docs/design.md, "Configuration").

A task file (``cfg/<name>.yaml``, registered by ``cfg.TASKS``) has an ``env`` section (``envs.env_cfg.EnvCfg``)
and a ``train`` section (``multicritic_ppo.train_cfg.TrainCfg``).

    cfg = load_task("anymal_d_arm_stand", ["env.sim.num_envs=64"])
    cfg = task_from_dict(yaml_load(open("logs/.../config.yaml")), ["train.max_iterations=10"])
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from cfg import TASKS, apply_overrides, from_dict, to_dict
from cfg.registry import HEADER_KEY, qualify
from multicritic_ppo.train_cfg import TrainCfg

from .env_cfg import EnvCfg


@dataclass(frozen=True)
class TaskCfg:
    env: EnvCfg
    train: TrainCfg = TrainCfg()


def load_task(name: str, overrides: Sequence[str] = ()) -> TaskCfg:
    """The frozen typed config of a registered task with dotted overrides (shorthands qualified)."""
    return TASKS.load(name, TaskCfg, overrides)


def task_from_dict(raw: Mapping, overrides: Sequence[str] = ()) -> TaskCfg:
    """A task config from plain data (a run's saved ``config.yaml``, ``to_dict`` of a loaded one), completed
    with the schema's defaults, with dotted overrides applied."""
    raw = {k: v for k, v in raw.items() if k != HEADER_KEY}
    full = to_dict(from_dict(TaskCfg, raw))
    return from_dict(TaskCfg, apply_overrides(full, [qualify(full, o) for o in overrides]))
