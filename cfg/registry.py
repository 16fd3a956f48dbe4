"""The task registry: task name -> YAML file in ``cfg/`` (SPEC 6).

A task is configuration only: one YAML file (a short diff over ``base.yaml``) with an ``env`` and a
``train`` section, loaded into the typed schema ``cfg.schema.TaskCfg``.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from .loader import ConfigError, apply_overrides, closest, from_dict, load_yaml

CFG_DIR = os.path.dirname(os.path.abspath(__file__))


@dataclass(frozen=True)
class TaskSpec:
    """One registered task."""

    name: str
    yaml_file: str  # relative to cfg/
    gym_id: str  # gymnasium id of the vectorized env, e.g. "AnymalDArm-v0"
    description: str

    @property
    def path(self) -> str:
        return os.path.join(CFG_DIR, self.yaml_file)


class TaskRegistry:
    """Named tasks; asking for an unknown one is an error that names the closest valid ones."""

    def __init__(self) -> None:
        self._tasks: dict[str, TaskSpec] = {}

    def register(self, spec: TaskSpec) -> None:
        if spec.name in self._tasks:
            raise ValueError(f"task '{spec.name}' is already registered")
        self._tasks[spec.name] = spec

    def names(self) -> list[str]:
        return sorted(self._tasks)

    def get(self, name: str) -> TaskSpec:
        if name not in self._tasks:
            hint = closest(name, self.names())
            hint_txt = f"; did you mean {' or '.join(repr(h) for h in hint)}?" if hint else ""
            raise ConfigError(f"unknown task '{name}'{hint_txt} (registered: {', '.join(self.names())})")
        return self._tasks[name]

    def raw(self, name: str, overrides: Sequence[str] = ()) -> dict:
        """The task's merged YAML with the overrides applied (plain data)."""
        return apply_overrides(load_yaml(self.get(name).path), overrides)

    def load(self, name: str, schema: type, overrides: Sequence[str] = ()) -> Any:
        """The task's frozen typed config."""
        return from_dict(schema, self.raw(name, overrides))
