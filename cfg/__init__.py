"""Configuration: YAML task files (this folder), the typed loader and the task registry (SPEC 6)."""

from .loader import ConfigError, apply_overrides, deep_merge, dump_yaml, from_dict, load_yaml, to_dict
from .registry import CFG_DIR, TaskRegistry, TaskSpec

TASKS = TaskRegistry()
"""The registered tasks (filled in by ``cfg.tasks``)."""

__all__ = ["CFG_DIR", "TASKS", "ConfigError", "TaskRegistry", "TaskSpec", "apply_overrides", "deep_merge",
           "dump_yaml", "from_dict", "load_yaml", "to_dict"]
