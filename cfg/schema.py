"""The typed schema of a task file: an ``env`` section (envs.env_cfg.EnvCfg)."""

from __future__ import annotations

from dataclasses import dataclass

from envs.env_cfg import EnvCfg


@dataclass(frozen=True)
class TaskCfg:
    env: EnvCfg
