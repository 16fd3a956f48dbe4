"""Configuration: YAML task files (this folder), the typed loader and the task registry
(docs/design.md, "Configuration"). A leaf package: it imports nothing of the project; the schemas it loads
into are the packages' own (``envs.env_cfg.EnvCfg``, ``multicritic_ppo.train_cfg.TrainCfg``, together
``envs.tasks.TaskCfg``)."""

from .loader import (ConfigError, apply_overrides, config_diff, deep_merge, dump_yaml, from_dict, load_yaml,
                     to_dict)
from .registry import CFG_DIR, TaskRegistry, TaskSpec

TASKS = TaskRegistry.discover(CFG_DIR)
"""The registered tasks: every task file in this folder."""

__all__ = ["CFG_DIR", "TASKS", "ConfigError", "TaskRegistry", "TaskSpec", "apply_overrides", "config_diff",
           "deep_merge", "dump_yaml", "from_dict", "load_yaml", "to_dict"]
