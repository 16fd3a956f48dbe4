"""The evaluation env: the task's env on the evaluation's ground (``Ground``: flat by default, or one level of
the rough terrain) without randomization (but a perturbation's), with the evaluation's fall as its terminations
(``deploy.fall``: fixed, not the checkpoint's curriculum values), at the checkpoint's iteration.
``env_overrides`` is the one place these settings are made."""

from __future__ import annotations

from dataclasses import dataclass

EVAL_OVERRIDES = ("env.randomization.enabled=false", "env.sim.episode_length_s=1000.0")
GROUNDS = ("plane", "rough")


@dataclass(frozen=True)
class Ground:
    """The ground an evaluation runs on: ``plane``, or ``rough`` with every tile at ``level`` of the task's
    terrain (None: its hardest, ``env.terrain.num_levels - 1``), the envs in the middle of the grid."""

    type: str = "plane"
    level: int | None = None

    def __post_init__(self) -> None:
        if self.type not in GROUNDS:
            raise ValueError(f"unknown terrain '{self.type}': one of {', '.join(GROUNDS)}")
        if self.type == "plane" and self.level is not None:
            raise ValueError("a terrain level needs the rough terrain (--terrain rough)")

    def resolved_level(self, task_cfg) -> int | None:
        """The level on rough ground (the hardest when none was given); None on the plane."""
        if self.type == "plane":
            return None
        return task_cfg.env.terrain.num_levels - 1 if self.level is None else self.level

    def name(self, task_cfg) -> str:
        """``plane`` or ``rough level <l> of <L>``: what the tables and records name."""
        if self.type == "plane":
            return "plane"
        return f"rough level {self.resolved_level(task_cfg)} of {task_cfg.env.terrain.num_levels - 1}"

    def overrides(self, task_cfg) -> list[str]:
        if self.type == "plane":
            return ["env.terrain.type=plane"]
        return ["env.terrain.type=rough", "env.terrain.curriculum=false",
                f"env.terrain.fixed_level={self.resolved_level(task_cfg)}"]


def env_overrides(task_cfg, num_envs: int, perturbation=None, ground: Ground = Ground()) -> list[str]:
    """The overrides that turn the task's env config into the evaluation's, of ``num_envs`` envs, on ``ground``,
    under ``perturbation`` (an ``envs.eval.perturb.Perturbation``; its overrides come last)."""
    from deploy import fall
    from robots import ROBOTS
    from robots.spec import physics_timestep

    sim = task_cfg.env.sim
    timestep = physics_timestep(ROBOTS[task_cfg.env.robot.name], sim.timestep)
    return [*EVAL_OVERRIDES, *ground.overrides(task_cfg), *fall.env_overrides(), f"env.sim.num_envs={num_envs}",
            *(perturbation.overrides(timestep, sim.decimation) if perturbation is not None else [])]


def eval_env_cfg(task_cfg, num_envs: int, perturbation=None, ground: Ground = Ground()):
    """The evaluation env's config (``env_overrides``). A perturbation the task cannot take, or a level it does
    not have, is a ConfigError here."""
    from cfg.loader import to_dict
    from envs.tasks import task_from_dict

    return task_from_dict(to_dict(task_cfg), env_overrides(task_cfg, num_envs, perturbation, ground)).env


def check_perturbations(task_cfg, perturbations, ground: Ground = Ground()) -> None:
    """Every one of ``perturbations`` fits the task on ``ground`` (a ConfigError otherwise) before any runs."""
    for perturbation in perturbations:
        eval_env_cfg(task_cfg, 1, perturbation, ground)


def make_env(task_cfg, num_envs: int, device: str, iteration: int, perturbation=None, ground: Ground = Ground()):
    """The evaluation env (``eval_env_cfg``) at the checkpoint's iteration."""
    from envs import LocoManipEnv

    env = LocoManipEnv(eval_env_cfg(task_cfg, num_envs, perturbation, ground), device=device)
    env.set_iteration(iteration)
    return env


def commands_base_velocity(task_cfg) -> bool:
    """Whether the task trains on base-velocity commands (else it is a standing policy)."""
    bv = task_cfg.env.commands.base_velocity
    return any(lo != 0.0 or hi != 0.0 for lo, hi in (bv.lin_vel_x, bv.lin_vel_y, bv.ang_vel_z))
