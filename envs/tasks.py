"""Tasks: the typed schema of a task file and loading a registered task or a saved run's config
(docs/design.md, "Configuration").

A task file (``cfg/<name>.yaml``, registered by ``cfg.TASKS``) has an ``env`` section (``envs.env_cfg.EnvCfg``)
and a ``train`` section (``multicritic_ppo.train_cfg.TrainCfg``).

    cfg = load_task("anymal_d_arm_stand", ["env.sim.num_envs=64"])
    cfg = load_task("anymal_d_arm_cpu", iteration=5988)   # the settings of the stage that runs from 5988
    cfg = load_task("anymal_d_arm_cpu", iteration=7539, student_iteration=100)   # a student of 7539, see below
    cfg = task_from_dict(yaml_load(open("logs/.../config.yaml")), ["train.max_iterations=10"])

A task may list ``stages``: from its ``start_iteration`` on, a stage's ``overrides`` (dotted paths, as on the
command line) apply over the file; a stage goes on until the next one starts. Settings that cannot change in a
running env (the plant, the terrain) change this way, between two iterations of one run: ``train.py`` ends a
stage with a checkpoint, rebuilds the env and runner with the next stage's settings and resumes from it. The
order is file, then every stage started at ``iteration``, then the command line's overrides.

A distilled student learns on its teacher's stage: ``iteration`` is then the teacher's last (the plant, ground
and pushes it ended with, for the student's whole run); the task's ``distillation_stages`` (by the student's own
``student_iteration``, 0 allowed) apply over it: a student's own schedule (its randomization, its budget).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from cfg import TASKS, apply_overrides, from_dict, to_dict
from cfg.loader import one_line_yaml
from cfg.registry import HEADER_KEY, qualify
from multicritic_ppo.train_cfg import TrainCfg

from .env_cfg import EnvCfg


@dataclass(frozen=True)
class StageCfg:
    """From learning iteration ``start_iteration`` on, ``overrides`` ({dotted.path: value}) apply."""

    name: str
    start_iteration: int
    overrides: dict[str, Any] = field(default_factory=dict)


def _check_starts(stages: Sequence[StageCfg], key: str, first: int, why: str) -> None:
    for stage in stages:
        if stage.start_iteration < first:
            raise ValueError(f"{key}: stage '{stage.name}': start_iteration must be >= {first} ({why}), got "
                             f"{stage.start_iteration}")
    starts = [s.start_iteration for s in stages]
    if starts != sorted(set(starts)):
        raise ValueError(f"{key} must start at increasing iterations, got {starts}")


@dataclass(frozen=True)
class TaskCfg:
    env: EnvCfg
    train: TrainCfg = TrainCfg()
    stages: tuple[StageCfg, ...] = ()  # by learning iteration (a student: its teacher's last trained one's)
    distillation_stages: tuple[StageCfg, ...] = ()  # by a student's own iteration, for --distill runs only

    def __post_init__(self) -> None:
        _check_starts(self.stages, "stages", 1, "the file's settings are the first stage")
        _check_starts(self.distillation_stages, "distillation_stages", 0, "a student's first iteration is 0")


def load_task(name: str, overrides: Sequence[str] = (), iteration: int = 0,
              student_iteration: int | None = None) -> TaskCfg:
    """The frozen typed config of a registered task at learning iteration ``iteration`` (its stages that
    started by then applied) and, for a student, at its own ``student_iteration`` (its distillation stages
    that started by then over them), with dotted overrides (shorthands qualified) over it."""
    if not iteration and student_iteration is None:
        return TASKS.load(name, TaskCfg, overrides)
    plain = TASKS.load(name, TaskCfg, overrides)
    staged = stage_overrides(plain.stages, iteration)
    if student_iteration is not None:
        staged += stage_overrides(plain.distillation_stages, student_iteration)
    return TASKS.load(name, TaskCfg, [*staged, *overrides])


def stage_overrides(stages: Sequence[StageCfg], iteration: int) -> list[str]:
    """The ``path=value`` overrides of every stage started at ``iteration``, in order."""
    out = []
    for stage in stages:
        if stage.start_iteration <= iteration:
            out += [f"{path}={one_line_yaml(value)}" for path, value in stage.overrides.items()]
    return out


def current_stage(stages: Sequence[StageCfg], iteration: int) -> str | None:
    """The name of the stage running at ``iteration`` (None: the file's own settings)."""
    started = [s.name for s in stages if s.start_iteration <= iteration]
    return started[-1] if started else None


def next_stage_start(stages: Sequence[StageCfg], iteration: int) -> int | None:
    """The first iteration of the next stage after ``iteration`` (None: no stage follows)."""
    later = [s.start_iteration for s in stages if s.start_iteration > iteration]
    return min(later) if later else None


def next_boundary(cfg: TaskCfg, done: int, student: bool) -> int | None:
    """The run's own iteration after ``done`` at which its next stage starts (None: none follows): of its
    ``stages``, or for a student of its ``distillation_stages`` (its teacher's stage holds throughout)."""
    return next_stage_start(cfg.distillation_stages if student else cfg.stages, done)


def stage_names(cfg: TaskCfg, done: int, teacher_iteration: int | None) -> str | None:
    """The stages running at the run's own iteration ``done``: "<stage>", for a student (``teacher_iteration``
    given) "<its teacher's stage> + <its distillation stage>" (either may be missing)."""
    if teacher_iteration is None:
        return current_stage(cfg.stages, done)
    names = [current_stage(cfg.stages, teacher_iteration), current_stage(cfg.distillation_stages, done)]
    return " + ".join(n for n in names if n) or None


def task_from_dict(raw: Mapping, overrides: Sequence[str] = ()) -> TaskCfg:
    """A task config from plain data (a run's saved ``config.yaml``, ``to_dict`` of a loaded one), completed
    with the schema's defaults, with dotted overrides applied."""
    raw = {k: v for k, v in raw.items() if k != HEADER_KEY}
    full = to_dict(from_dict(TaskCfg, raw))
    return from_dict(TaskCfg, apply_overrides(full, [qualify(full, o) for o in overrides]))
