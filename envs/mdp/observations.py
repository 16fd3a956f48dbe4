"""Observations (SPEC 4.5, paper table 4): pure term functions and the groups they form.

policy (155)                                     privileged (32)
  joint_pos_history   72  q_{t-1..t-4} - q_0       feet_contact        4  1 if in contact
  projected_gravity    3  R_B^T (0, 0, -1)         feet_friction       4  static friction per foot
  base_lin_vel         3  R_B^T v_W [m/s]          feet_air_time       4  current air time [s]
  base_ang_vel         3  w_B [rad/s]              base_wrench         6  torso force, torque in B
  joint_pos           18  q_t - q_0 [rad]          base_push           6  last push (dv, dw) in B
  joint_vel           18  qdot_t [rad/s]           base_mass           1  torso mass change [kg]
  actions             18  a_{t-1}                  ee_wrench           6  EE force (and 0 torque) in B
  commands            20  (commands.manager)       ee_mass             1  EE payload [kg]
Joint order: actuator order (arm, then LF, LH, RF, RH). With ``observations.noise`` the student noise
U(+-noise_scale * range) of the table is added to the policy terms that have a range (distillation); the optional
group ``policy_clean`` is the same terms without noise (for the teacher).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import torch
from tensordict import TensorDict

from .. import lie
from ..env_cfg import ObservationsCfg

if TYPE_CHECKING:
    from ..env import LocoManipEnv

Term = Callable[["LocoManipEnv"], torch.Tensor]


# ------------------------------------------------------------------------------------- policy terms
def joint_pos_history(env: "LocoManipEnv") -> torch.Tensor:
    return (env.buffers.joint_pos_history - env.scene.default_joint_pos).flatten(1)


def projected_gravity(env: "LocoManipEnv") -> torch.Tensor:
    return env.robot.projected_gravity_b


def base_lin_vel(env: "LocoManipEnv") -> torch.Tensor:
    return env.robot.base_lin_vel_b


def base_ang_vel(env: "LocoManipEnv") -> torch.Tensor:
    return env.robot.base_ang_vel_b


def joint_pos(env: "LocoManipEnv") -> torch.Tensor:
    return env.robot.joint_pos - env.scene.default_joint_pos


def joint_vel(env: "LocoManipEnv") -> torch.Tensor:
    return env.robot.joint_vel


def actions(env: "LocoManipEnv") -> torch.Tensor:
    """The last action applied, a_{t-1} relative to the action the policy is about to take (raw: within
    +-ACTION_LIMIT sigma_a, larger ones reset their env, mdp.actions)."""
    return env.buffers.actions


def commands(env: "LocoManipEnv") -> torch.Tensor:
    return env.commands.vector(env.robot)


# --------------------------------------------------------------------------------- privileged terms
def feet_contact(env: "LocoManipEnv") -> torch.Tensor:
    return env.buffers.contact.float()


def feet_friction(env: "LocoManipEnv") -> torch.Tensor:
    return env.randomizer.friction


def feet_air_time(env: "LocoManipEnv") -> torch.Tensor:
    return env.buffers.air_time


def base_wrench(env: "LocoManipEnv") -> torch.Tensor:
    q, w = env.robot.base_quat_w, env.randomizer.torso_wrench.value
    return torch.cat((lie.quat_apply_inv(q, w[:, :3]), lie.quat_apply_inv(q, w[:, 3:])), dim=-1)


def base_push(env: "LocoManipEnv") -> torch.Tensor:
    r, q = env.randomizer, env.robot.base_quat_w
    recent = (r.push_age < env.cfg.observations.push_report_s).unsqueeze(-1)
    push = torch.cat((lie.quat_apply_inv(q, r.push[:, :3]), lie.quat_apply_inv(q, r.push[:, 3:])), dim=-1)
    return torch.where(recent, push, 0.0)


def base_mass(env: "LocoManipEnv") -> torch.Tensor:
    return env.randomizer.torso_mass_delta.unsqueeze(-1)


def ee_wrench(env: "LocoManipEnv") -> torch.Tensor:
    force_b = lie.quat_apply_inv(env.robot.base_quat_w, env.randomizer.ee_force.value)
    return torch.cat((force_b, torch.zeros_like(force_b)), dim=-1)


def ee_mass(env: "LocoManipEnv") -> torch.Tensor:
    return env.randomizer.ee_mass.unsqueeze(-1)


POLICY_TERMS: tuple[tuple[str, Term, int], ...] = (
    ("joint_pos_history", joint_pos_history, 72),
    ("projected_gravity", projected_gravity, 3),
    ("base_lin_vel", base_lin_vel, 3),
    ("base_ang_vel", base_ang_vel, 3),
    ("joint_pos", joint_pos, 18),
    ("joint_vel", joint_vel, 18),
    ("actions", actions, 18),
    ("commands", commands, 20),
)
PRIVILEGED_TERMS: tuple[tuple[str, Term, int], ...] = (
    ("feet_contact", feet_contact, 4),
    ("feet_friction", feet_friction, 4),
    ("feet_air_time", feet_air_time, 4),
    ("base_wrench", base_wrench, 6),
    ("base_push", base_push, 6),
    ("base_mass", base_mass, 1),
    ("ee_wrench", ee_wrench, 6),
    ("ee_mass", ee_mass, 1),
)


def layout(terms: tuple[tuple[str, Term, int], ...]) -> dict[str, slice]:
    """Column slice of each term in its group."""
    out, start = {}, 0
    for name, _, dim in terms:
        out[name] = slice(start, start + dim)
        start += dim
    return out


class ObservationManager:
    """Builds the observation groups; adds the student noise when configured."""

    def __init__(self, cfg: ObservationsCfg, history_length_in_terms: int, gen: torch.Generator):
        if cfg.history_length != history_length_in_terms:
            raise ValueError(f"observations.history_length must be {history_length_in_terms} for the policy layout")
        unknown = set(cfg.noise_ranges) - {name for name, _, _ in POLICY_TERMS}
        if unknown:
            raise ValueError(f"observations.noise_ranges: unknown terms {sorted(unknown)}")
        self.cfg, self.gen = cfg, gen
        self.policy_slices = layout(POLICY_TERMS)
        self.privileged_slices = layout(PRIVILEGED_TERMS)
        self._noise_scale: torch.Tensor | None = None

    def _noise(self, policy: torch.Tensor) -> torch.Tensor:
        if self._noise_scale is None:
            scale = torch.zeros(policy.shape[1], device=policy.device)
            for name, rng in self.cfg.noise_ranges.items():
                scale[self.policy_slices[name]] = rng * self.cfg.noise_scale
            self._noise_scale = scale
        u = torch.rand(policy.shape, generator=self.gen, device=policy.device)
        return (2.0 * u - 1.0) * self._noise_scale

    def compute(self, env: "LocoManipEnv") -> TensorDict:
        policy = torch.cat([term(env) for _, term, _ in POLICY_TERMS], dim=-1)
        privileged = torch.cat([term(env) for _, term, _ in PRIVILEGED_TERMS], dim=-1)
        groups = {"policy": policy, "privileged": privileged}
        if self.cfg.noise:
            groups["policy"] = policy + self._noise(policy)
        if self.cfg.clean_copy:
            groups["policy_clean"] = policy
        return TensorDict(groups, batch_size=[policy.shape[0]], device=policy.device)
