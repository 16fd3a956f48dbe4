"""Tracking errors, the one place where they are computed: the tracking rewards (``mdp.rewards``) and the
env's episode metrics read the same numbers.

    base:  e_v = v_hat_xy - v_xy                                        (base frame) [m/s]
    EE:    e_r = r_EE,t - (r_EE,t-1 + v_hat dt)                          (task frame) [m]
           e_R = R_EE,t boxminus (R_EE,t-1 boxplus w_hat dt)             [rad]
with r_EE,t-1, R_EE,t-1 the EE pose the twist command (v_hat, w_hat) was computed from (``mdp.buffers``);
    EE velocity:  e_v = (r_EE,t - r_EE,t-1) / dt - (p_t - p_t-1) / dt    (task frame) [m/s]
with p_t the waypoint of this step's command and p_t-1 the previous step's: the measured EE velocity against
the path's, as the protocol's dr_dot scores it (deploy.metrics). Since r_EE,t - p_t is the position error e_r,
e_v = (e_r,t - e_r,t-1) / dt: the step's change of the position error.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from .. import lie

if TYPE_CHECKING:
    from ..env import LocoManipEnv


def base_lin_vel_xy_error(env: "LocoManipEnv") -> torch.Tensor:
    """e_v (N, 2)."""
    return env.commands.base_velocity.command[:, :2] - env.robot.base_lin_vel_b[:, :2]


def ee_step_error(env: "LocoManipEnv") -> tuple[torch.Tensor, torch.Tensor]:
    """(e_r (N, 3), e_R (N, 3)): the EE pose now against the step the twist command asked for."""
    ee, b, dt = env.commands.ee, env.buffers, env.step_dt
    pos_error = env.robot.ee_pos_t - (b.prev_ee_pos_t + ee.lin_vel * dt)
    orient_error = lie.boxminus(env.robot.ee_quat_t, lie.boxplus(b.prev_ee_quat_t, ee.ang_vel * dt))
    return pos_error, orient_error


def ee_path_vel_error(env: "LocoManipEnv") -> torch.Tensor:
    """e_v (N, 3): the EE's velocity over the step against the path's (waypoint to waypoint)."""
    b = env.buffers
    return ((env.robot.ee_pos_t - b.prev_ee_pos_t) - (b.waypoint_pos_t - b.prev_waypoint_pos_t)) / env.step_dt
