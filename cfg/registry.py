"""The task registry: task name -> YAML file in ``cfg/`` (docs/design.md, "Configuration").

A task is configuration only: one YAML file ``cfg/<name>.yaml`` (a short diff over ``base.yaml``) with a
``task:`` header (``gym_id``, ``description``), an ``env`` and a ``train`` section. Every such file in
``cfg/`` is a registered task (``TaskRegistry.discover``), so a new task is a new file. ``load`` turns one
into a typed schema given by the caller (``envs.tasks.TaskCfg``): this package imports nothing of the project.
A file that cannot be read (invalid YAML, a malformed header) breaks only its own task: discovery records why,
and asking for that task is a one-line ``ConfigError`` naming the file (and line); every other task works.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import glob

from .loader import ConfigError, apply_overrides, closest, from_dict, load_yaml, read_yaml_file, to_dict

CFG_DIR = os.path.dirname(os.path.abspath(__file__))
HEADER_KEY = "task"  # the header of a task file: {gym_id: ..., description: ...}


@dataclass(frozen=True)
class TaskSpec:
    """One registered task."""

    name: str
    yaml_file: str  # relative to cfg/ (absolute: a task of another folder)
    gym_id: str  # gymnasium id of the vectorized env, e.g. "AnymalDArm-v0"
    description: str

    @property
    def path(self) -> str:
        return os.path.join(CFG_DIR, self.yaml_file)


def qualify(full: dict, override: str) -> str:
    """Prefix a shorthand override with its top-level section: ``rewards.loco.scale=5`` means
    ``env.rewards.loco.scale=5`` when ``rewards`` is a key of exactly one section."""
    key = override.split("=", 1)[0].split(".")[0]
    if key in full:
        return override
    owners = [section for section, value in full.items() if isinstance(value, dict) and key in value]
    if len(owners) == 1:
        return f"{owners[0]}.{override}"
    if len(owners) > 1:
        raise ConfigError(f"override '{override}' is ambiguous: '{key}' is in {owners}; write the full path")
    paths = list(full) + [f"{sec}.{k}" for sec, v in full.items() if isinstance(v, dict) for k in v]
    hint = closest(key, [p.split(".")[-1] for p in paths])
    near = [p for p in paths if p.split(".")[-1] in hint]
    raise ConfigError(f"override '{override}': unknown key '{key}'; closest: {near} (top level: {list(full)})")


class TaskRegistry:
    """Named tasks; asking for an unknown one is an error that names the closest valid ones, asking for one whose
    file could not be read is that file's error."""

    def __init__(self) -> None:
        self._tasks: dict[str, TaskSpec] = {}
        self._broken: dict[str, str] = {}  # task name -> why its file could not be read

    def register(self, spec: TaskSpec) -> None:
        if spec.name in self._tasks:
            raise ValueError(f"task '{spec.name}' is already registered")
        self._tasks[spec.name] = spec

    @staticmethod
    def discover(folder: str) -> "TaskRegistry":
        """Every ``<name>.yaml`` in ``folder`` with a ``task:`` header, as the task ``<name>``; a file that cannot
        be read is recorded as a broken task (its error raised by ``get``), not raised here."""
        registry = TaskRegistry()
        inside = os.path.abspath(folder) == CFG_DIR
        for path in sorted(glob.glob(os.path.join(folder, "*.yaml"))):
            name = os.path.splitext(os.path.basename(path))[0]
            try:
                header = _header(path)
            except (ConfigError, OSError) as err:
                registry._broken[name] = str(err) if isinstance(err, ConfigError) else f"{path}: cannot read ({err})"
                continue
            if header is not None:
                yaml_file = os.path.relpath(path, CFG_DIR) if inside else os.path.abspath(path)
                registry.register(TaskSpec(name, yaml_file, header["gym_id"], header["description"]))
        return registry

    def names(self) -> list[str]:
        return sorted(self._tasks)

    def get(self, name: str) -> TaskSpec:
        if name in self._broken:
            raise ConfigError(self._broken[name])
        if name not in self._tasks:
            hint = closest(name, [*self.names(), *self._broken])
            hint_txt = f"; did you mean {' or '.join(repr(h) for h in hint)}?" if hint else ""
            raise ConfigError(f"unknown task '{name}'{hint_txt} (registered: {', '.join(self.names())})")
        return self._tasks[name]

    def load(self, name: str, schema: type, overrides: Sequence[str] = ()) -> Any:
        """The task's frozen typed config, with dotted overrides applied.

        The YAML is first completed with the schema's defaults, so an override may set any field of the
        schema, also one the YAML does not write out.
        """
        spec = self.get(name)
        try:
            raw = load_yaml(spec.path)
            raw.pop(HEADER_KEY, None)
            full = to_dict(from_dict(schema, raw))
        except ConfigError as err:
            raise ConfigError(str(err) if str(err).startswith(spec.path) else f"{spec.path}: {err}") from None
        return from_dict(schema, apply_overrides(full, [qualify(full, o) for o in overrides]))


def _header(path: str) -> dict | None:
    """The ``task:`` header of a YAML file (None: the file is no task, e.g. ``base.yaml``); ``ConfigError`` for
    invalid YAML or a malformed header."""
    data = read_yaml_file(path)
    header = data.get(HEADER_KEY) if isinstance(data, dict) else None
    if header is not None and (not isinstance(header, dict) or set(header) != {"gym_id", "description"}):
        raise ConfigError(f"{path}: the header must be '{HEADER_KEY}: {{gym_id: ..., description: ...}}', "
                          f"got {header!r}")
    return header
