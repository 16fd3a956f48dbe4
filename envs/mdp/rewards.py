"""Reward terms (docs/design.md, "Reward groups"), paper table 5: small pure functions
``f(env, **params) -> (N,)``.

Kernel: Phi(v, s) = exp(-v.v / s) (the table's second argument is s = sigma^2). A term returns its raw
value; the reward manager multiplies it by weight * group scale * dt in one place. Terms read the state
after the physics step (``env.robot``, ``env.buffers``) and the commands of the previous step; none of
them changes any state. Names say quantity and kernel. Joint terms take ``joints``, a selection by name
(``envs.scene.Scene.joint_ids``: "arm", "legs", or joint-name regular expressions).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from .. import lie
from . import errors
from .terms import Joints

if TYPE_CHECKING:
    from ..env import LocoManipEnv


def phi(v: torch.Tensor, s: float) -> torch.Tensor:
    """exp(-|v|^2 / s), |v| over the last axis."""
    return torch.exp(-(v * v).sum(dim=-1) / s)


def phi_scalar(x: torch.Tensor, s: float) -> torch.Tensor:
    """exp(-x^2 / s) elementwise (Phi of a scalar quantity)."""
    return torch.exp(-(x * x) / s)


# -------------------------------------------------------------------------------------- locomotion
def base_lin_vel_xy_exp(env: "LocoManipEnv", s: float = 0.1) -> torch.Tensor:
    """Phi(v_hat_xy - v_xy): base linear velocity tracking, base frame [m/s] (mdp.errors)."""
    return phi(errors.base_lin_vel_xy_error(env), s)


def base_ang_vel_z_exp(env: "LocoManipEnv", s: float = 0.05) -> torch.Tensor:
    """Phi(w_hat_z - w_z): base yaw rate tracking [rad/s]."""
    return phi_scalar(env.commands.base_velocity.command[:, 2] - env.robot.base_ang_vel_b[:, 2], s)


def base_height_exp(env: "LocoManipEnv", s: float = 0.1, target: float | None = None) -> torch.Tensor:
    """Phi(h_hat - h): torso height above the ground [m]; target None = the robot's nominal height."""
    h_hat = env.scene.robot.nominal_base_height if target is None else target
    return phi_scalar(h_hat - env.robot.base_height, s)


def base_height_deficit_l2(env: "LocoManipEnv", target: float) -> torch.Tensor:
    """max(0, h_min - h)^2 [m^2]: the torso's depth below ``target`` = h_min, unbounded where Phi(h_hat - h)
    saturates (with s = 0.02 a 0.2 m crouch keeps 0.14 of the kernel's pay and a 0.3 m one 0.01: once low,
    lower costs almost nothing). Zero at and above h_min; weigh it negative."""
    return torch.clamp(target - env.robot.base_height, min=0.0) ** 2


def base_roll_pitch_exp(env: "LocoManipEnv", s: float = 0.1) -> torch.Tensor:
    """Phi(theta_xy): torso roll and pitch angles [rad]."""
    return phi(lie.roll_pitch(env.robot.base_quat_w), s)


def base_lin_vel_z_exp(env: "LocoManipEnv", s: float = 0.2) -> torch.Tensor:
    """Phi(v_z): torso vertical velocity, base frame [m/s]."""
    return phi_scalar(env.robot.base_lin_vel_b[:, 2], s)


def base_ang_vel_xy_exp(env: "LocoManipEnv", s: float = 0.2) -> torch.Tensor:
    """Phi(w_xy): torso roll and pitch rates [rad/s]."""
    return phi(env.robot.base_ang_vel_b[:, :2], s)


def is_alive(env: "LocoManipEnv") -> torch.Tensor:
    """1 while not terminated."""
    return (~env.terminated).float()


def is_terminated(env: "LocoManipEnv") -> torch.Tensor:
    """1 on a termination (time-outs are not terminations)."""
    return env.terminated.float()


def undesired_robot_contacts(env: "LocoManipEnv", threshold: float = 1.0) -> torch.Tensor:
    """Number of torso, thigh and shank contacts with the ground above ``threshold`` [N]."""
    return (env.robot.robot_contact_force > threshold).sum(dim=-1).float()


def action_rate_exp(env: "LocoManipEnv", s: float, joints: Joints) -> torch.Tensor:
    """Phi(a_t - a_t-1) over the selected joints."""
    j = env.scene.joint_ids(joints)
    return phi(env.buffers.actions[:, j] - env.buffers.prev_actions[:, j], s)


def joint_torque_exp(env: "LocoManipEnv", s: float, joints: Joints) -> torch.Tensor:
    """Phi(tau) over the selected joints [N m]."""
    return phi(env.robot.joint_torque[:, env.scene.joint_ids(joints)], s)


def joint_vel_exp(env: "LocoManipEnv", s: float, joints: Joints) -> torch.Tensor:
    """Phi(qdot) over the selected joints [rad/s]."""
    return phi(env.robot.joint_vel[:, env.scene.joint_ids(joints)], s)


# the paper's table names of the three above, per joint group
def leg_action_rate_exp(env: "LocoManipEnv", s: float = 0.1, joints: Joints = "legs") -> torch.Tensor:
    """Phi(a_legs,t - a_legs,t-1)."""
    return action_rate_exp(env, s, joints)


def leg_torque_exp(env: "LocoManipEnv", s: float = 40.0, joints: Joints = "legs") -> torch.Tensor:
    """Phi(tau_legs) [N m]."""
    return joint_torque_exp(env, s, joints)


def leg_joint_vel_exp(env: "LocoManipEnv", s: float = 4.0, joints: Joints = "legs") -> torch.Tensor:
    """Phi(qdot_legs) [rad/s]."""
    return joint_vel_exp(env, s, joints)


# ------------------------------------------------------------------------------------ manipulation
def ee_pos_exp(env: "LocoManipEnv", s: float = 0.005) -> torch.Tensor:
    """Phi(r_EE,t - (r_EE,t-1 + v_hat dt)): EE position vs the commanded step, task frame [m] (mdp.errors)."""
    return phi(errors.ee_step_error(env)[0], s)


def ee_orient_exp(env: "LocoManipEnv", s: float = 0.01) -> torch.Tensor:
    """Phi(R_EE,t boxminus (R_EE,t-1 boxplus w_hat dt)): EE orientation vs the commanded step [rad] (mdp.errors)."""
    return phi(errors.ee_step_error(env)[1], s)


def ee_path_vel_exp(env: "LocoManipEnv", s: float = 0.01) -> torch.Tensor:
    """Phi((r_EE,t - r_EE,t-1) / dt - (p_t - p_t-1) / dt): the EE velocity against the path's (waypoints p),
    task frame [m/s] (mdp.errors); the protocol's dr_dot, which the position kernels barely see (a 0.2 m/s
    shake is 4 mm per 50 Hz step: Phi(4 mm, 0.001) = 0.98). Not in the paper."""
    return phi(errors.ee_path_vel_error(env), s)


def undesired_arm_contacts(env: "LocoManipEnv", threshold: float = 1.0) -> torch.Tensor:
    """Number of arm links in contact (ground, torso or legs) above ``threshold`` [N]."""
    return (env.robot.arm_contact_force > threshold).sum(dim=-1).float()


def arm_action_rate_exp(env: "LocoManipEnv", s: float = 0.5, joints: Joints = "arm") -> torch.Tensor:
    """Phi(a_arm,t - a_arm,t-1)."""
    return action_rate_exp(env, s, joints)


def arm_torque_exp(env: "LocoManipEnv", s: float = 40.0, joints: Joints = "arm") -> torch.Tensor:
    """Phi(tau_arm) [N m]."""
    return joint_torque_exp(env, s, joints)


def arm_joint_vel_exp(env: "LocoManipEnv", s: float = 4.0, joints: Joints = "arm") -> torch.Tensor:
    """Phi(qdot_arm) [rad/s]."""
    return joint_vel_exp(env, s, joints)


def arm_joint_limits(env: "LocoManipEnv", soft_ratio: float = 0.95, joints: Joints = "arm") -> torch.Tensor:
    """sum_j max(0, q_j - u_j) + max(0, l_j - q_j) over the arm joints [rad], a penalty (negative weight).

    [l_j, u_j] is the joint range shrunk about its middle m_j to ``soft_ratio`` of its width:
    l_j, u_j = m_j -+ soft_ratio (q_max,j - q_min,j) / 2. Not in the paper: the CPU recipe's guard against
    the wrist drifting onto its stops (with q5 = 0 the axes of q4 and q6 align, so q4 - q6 costs nothing
    in the tracking rewards until q5 moves and q6 sits on its limit).
    """
    j = env.scene.joint_ids(joints)
    q = env.robot.joint_pos[:, j]
    lo, hi = env.scene.joint_lower[j], env.scene.joint_upper[j]
    mid, half = (hi + lo) / 2, soft_ratio * (hi - lo) / 2
    return ((q - (mid + half)).clamp_min(0.0) + ((mid - half) - q).clamp_min(0.0)).sum(dim=-1)


def action_out_of_range(env: "LocoManipEnv", joints: Joints = "arm") -> torch.Tensor:
    """sum_j max(0, |a_j| / sigma_a - c_j) over the selected joints: how far the actions lie beyond the clamp of
    the action mapping (mdp.actions: q* = q_ref + s clamp(a / sigma_a, -c, c)), a penalty (negative weight).

    Beyond the clamp an action moves nothing, so no tracking reward pulls a policy mean that drifted there back:
    run v4a/v4 of the CPU recipe ended with the forearm rotation, wrist flexion and wrist rotation on their
    bounds ~97 % of the time. Not in the paper.
    """
    j = env.scene.joint_ids(joints)
    return (env.buffers.actions[:, j].abs() / env.action.sigma - env.action.clamp[j]).clamp_min(0.0).sum(dim=-1)


# -------------------------------------------------------------------------------- contact schedule
def feet_contact_schedule(env: "LocoManipEnv", s_force: float = 1.0, s_height: float = 0.05,
                          s_slip: float = 0.01, threshold: float = 1.0, free_after_push: float = 0.0) -> torch.Tensor:
    """sum_f (1 - C_f) Phi(F_f, s_force) Phi(h_hat_f - h_f, s_height) + sum_f C_f [F_f,z > threshold] Phi(v_f,xy, s_slip),
    times ``_on_schedule``: 0 for a standing env pushed less than ``free_after_push`` s ago (its stance reward is
    off whatever its feet do, so stepping costs nothing; keep it within ``env.observations.push_report_s``, the
    time the critic sees the push, or the reward changes unobserved).

    Swing feet are rewarded for no force and the commanded height; stance feet for being loaded without
    slipping. F [N], h [m], v [m/s].
    """
    desired = env.commands.gait.desired_contact  # C_f (N, F)
    loaded = (env.robot.foot_force_w[..., 2] > threshold).float()
    stance = desired * loaded * phi(env.robot.foot_vel_w[..., :2], s_slip)
    schedule = _swing_per_foot(env, s_force, s_height).sum(dim=-1) + stance.sum(dim=-1)
    return schedule * _on_schedule(env, free_after_push)


def _on_schedule(env: "LocoManipEnv", free_after_push: float) -> torch.Tensor:
    """(N,) 1 where the contact schedule binds; 0 where the env's gait has no swing phase (the stand gait) and
    its torso was pushed less than ``free_after_push`` [s] ago: its feet may step to recover (0: never free)."""
    pushed = env.randomized.push_age < free_after_push
    return (~(pushed & ~env.commands.gait.stepping)).float()


def feet_swing_height_exp(env: "LocoManipEnv", s_height: float, s_force: float = 1.0) -> torch.Tensor:
    """sum_f (1 - C_f) Phi(F_f, s_force) Phi(h_hat_f - h_f, s_height): the swing part of the contact schedule
    alone, for a kernel sharper than the schedule's (Phi(0.065 m, 0.05) = 0.92: a foot that shuffles 1.5 cm
    high under an 8 cm command keeps 92 % of the schedule's swing reward; with s_height 0.002, 12 %)."""
    return _swing_per_foot(env, s_force, s_height).sum(dim=-1)


def _swing_per_foot(env: "LocoManipEnv", s_force: float, s_height: float) -> torch.Tensor:
    """(N, F) (1 - C_f) Phi(F_f, s_force) Phi(h_hat_f - h_f, s_height)."""
    height_error = env.commands.gait.swing_height - env.robot.foot_height
    force = phi(env.robot.foot_force_w, s_force)
    return (1 - env.commands.gait.desired_contact) * force * phi_scalar(height_error, s_height)


def feet_air_time_variance(env: "LocoManipEnv", max_time: float = 0.5, stepping_only: bool = False) -> torch.Tensor:
    """Var_f(last air time) + Var_f(last contact time), times clipped at ``max_time`` [s^2]; with
    ``stepping_only`` 0 where the env's gait has no swing phase (the stand gait: its timers are the last walk's,
    and one recovery step would be charged on every step until the env walks again)."""
    air = env.buffers.last_air_time.clamp(max=max_time)
    contact = env.buffers.last_contact_time.clamp(max=max_time)
    variance = air.var(dim=-1) + contact.var(dim=-1)
    return variance * env.commands.gait.stepping.float() if stepping_only else variance


def feet_air_time(env: "LocoManipEnv") -> torch.Tensor:
    """sum_f first_contact_f * t_air,f [s]: rewards the air time of each step at touch-down, only while
    the env's gait has swing phases (not for the stand gait)."""
    landed = env.buffers.first_contact.float() * env.buffers.last_air_time
    return landed.sum(dim=-1) * env.commands.gait.stepping.float()
