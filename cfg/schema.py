"""The typed schema of a task file: an ``env`` section (envs.env_cfg.EnvCfg) and a ``train`` section
(multicritic_ppo.train_cfg.TrainCfg)."""

from __future__ import annotations

from dataclasses import dataclass

from envs.env_cfg import EnvCfg
from multicritic_ppo.train_cfg import TrainCfg


@dataclass(frozen=True)
class TaskCfg:
    env: EnvCfg
    train: TrainCfg = TrainCfg()
