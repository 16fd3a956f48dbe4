"""The evaluation env: the task's env on flat ground without randomization (but a perturbation's), with the
evaluation's fall as its terminations (``deploy.fall``: fixed, not the checkpoint's curriculum values), at the
checkpoint's iteration. ``env_overrides`` is the one place these settings are made."""

from __future__ import annotations

EVAL_OVERRIDES = ("env.randomization.enabled=false", "env.terrain.type=plane", "env.sim.episode_length_s=1000.0")


def env_overrides(task_cfg, num_envs: int, perturbation=None) -> list[str]:
    """The overrides that turn the task's env config into the evaluation's, of ``num_envs`` envs, under
    ``perturbation`` (an ``envs.eval.perturb.Perturbation``; its overrides come last)."""
    from deploy import fall
    from robots import ROBOTS
    from robots.spec import physics_timestep

    sim = task_cfg.env.sim
    timestep = physics_timestep(ROBOTS[task_cfg.env.robot.name], sim.timestep)
    return [*EVAL_OVERRIDES, *fall.env_overrides(), f"env.sim.num_envs={num_envs}",
            *(perturbation.overrides(timestep, sim.decimation) if perturbation is not None else [])]


def eval_env_cfg(task_cfg, num_envs: int, perturbation=None):
    """The evaluation env's config (``env_overrides``). A perturbation the task cannot take is a ConfigError
    here."""
    from cfg.loader import to_dict
    from envs.tasks import task_from_dict

    return task_from_dict(to_dict(task_cfg), env_overrides(task_cfg, num_envs, perturbation)).env


def check_perturbations(task_cfg, perturbations) -> None:
    """Every one of ``perturbations`` fits the task (a ConfigError otherwise) before any of them runs."""
    for perturbation in perturbations:
        eval_env_cfg(task_cfg, 1, perturbation)


def make_env(task_cfg, num_envs: int, device: str, iteration: int, perturbation=None):
    """The evaluation env (``eval_env_cfg``) at the checkpoint's iteration."""
    from envs import LocoManipEnv

    env = LocoManipEnv(eval_env_cfg(task_cfg, num_envs, perturbation), device=device)
    env.set_iteration(iteration)
    return env


def commands_base_velocity(task_cfg) -> bool:
    """Whether the task trains on base-velocity commands (else it is a standing policy)."""
    bv = task_cfg.env.commands.base_velocity
    return any(lo != 0.0 or hi != 0.0 for lo, hi in (bv.lin_vel_x, bv.lin_vel_y, bv.ang_vel_z))
