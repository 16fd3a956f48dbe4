"""The model-based whole-body baseline (standing): whole-body differential IK on Pinocchio producing all
joint targets at the control rate -- the simplest honest stand-in for the paper's whole-body MPC row.

Per control step of dt, from the measured state (q, v) with the velocity variables nu = Pinocchio's v (torso
twist 6 + joints), three tasks in strict priority (each solved in the null space of those above it):
  1. feet:    J_c nu = -K_c (p_c - p_c,0)               every foot stays where it stood at the reset (12 rows)
  2. EE:      J_ee nu = [v_d; w_d] + K e_ee              twist feed-forward + clamped pose feedback (6 rows)
  3. posture: nu = K_p [e_torso; q_default - q]          torso back to its reset height and upright (heading
                                                         free), joints to the default pose (a weak regulariser
                                                         of what is left)
with the level solutions  nu_k = nu_k-1 + (J_k N_k-1)^+ (t_k - J_k nu_k-1),  N_k = N_k-1 - (J_k N_k-1)^+ J_k N_k-1
(damped pseudo-inverses near singular poses). A joint at a limit that nu would push beyond is held (its
column removed, solved again). The joint part of nu is clipped to the velocity limits and integrated into the
commanded joints (within max_lead of the measured ones, as ``arm_ik``); the torso part is what the legs'
joint motion does to the torso while the feet stay.

What it leaves out, said plainly: no dynamics (no torques, no contact forces, no friction cones, no balance
beyond kinematics: the torso may only move as far as the feet's positions allow), no stepping (standing
only), and the PD drives' tracking is trusted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .kinematics import Kinematics, clamp_norm, damped_pinv, pose_error, quat_to_rotation


@dataclass(frozen=True)
class WbikCfg:
    feet_gain: float = 10.0  # [1/s] feedback on foot position errors
    pos_gain: float = 4.0  # [1/s] EE position feedback
    rot_gain: float = 4.0  # [1/s] EE orientation feedback
    posture_gain: float = 1.0  # [1/s] torso and joints back to their reference
    max_pos_error: float = 0.1  # [m]
    max_rot_error: float = 0.5  # [rad]
    damping: float = 0.05  # lambda at a singular pose
    damping_threshold: float = 0.04
    max_lead: float = 0.3  # [rad]
    velocity_scale: float = 1.0


class WholeBodyIk:
    """All joint targets (actuator order) that keep the feet and move the EE (one robot)."""

    def __init__(self, kinematics: Kinematics, dt: float, cfg: WbikCfg = WbikCfg()):
        self.kin, self.dt, self.cfg = kinematics, dt, cfg
        robot = kinematics.robot
        self.joints = np.arange(robot.num_joints)  # the actuator-order joints it gives targets for: all
        self.default = np.array(robot.default_joint_pos)
        self.max_speed = cfg.velocity_scale * np.array(robot.velocity_limits)
        self.q_cmd: np.ndarray | None = None  # commanded joints (actuator order)
        self.feet0: np.ndarray | None = None  # (F, 3) stance positions
        self.height0: float | None = None  # [m] torso height at the reset
        self.nu = np.zeros(kinematics.model.nv)

    def reset(self, q: np.ndarray) -> None:
        """Hold the feet where they are, the torso at its height and heading; joints from the measured ones."""
        kin = self.kin
        kin.update(q)
        self.feet0 = np.array([kin.pose(f)[0] for f in kin.feet])
        self.height0 = float(q[2])
        self.q_cmd = kin.joint_positions(q).copy()

    def velocity(self, q: np.ndarray, pos_des, rot_des, lin_vel_des, ang_vel_des) -> np.ndarray:
        """nu (nv,) of the three tasks at the measured q (joint limits not yet applied)."""
        return self._solve(q, pos_des, rot_des, lin_vel_des, ang_vel_des, np.ones(self.kin.model.nv, dtype=bool))

    def step(self, q: np.ndarray, v: np.ndarray | None, pos_des, rot_des, lin_vel_des=(0.0, 0.0, 0.0),
             ang_vel_des=(0.0, 0.0, 0.0)):
        """The joint targets (J,) of this control step (``v``, the measured velocity, is not used: the feet
        task anchors the torso)."""
        if self.q_cmd is None:
            self.reset(q)
        kin, measured = self.kin, self.kin.joint_positions(q)
        free = np.ones(kin.model.nv, dtype=bool)
        for _ in range(len(measured)):  # hold the joints that nu pushes beyond a limit, solve again
            nu = self._solve(q, pos_des, rot_des, lin_vel_des, ang_vel_des, free)
            qd = nu[kin.v_idx]
            out = ((self.q_cmd <= kin.lower + 1e-9) & (qd < 0)) | ((self.q_cmd >= kin.upper - 1e-9) & (qd > 0))
            if not out.any():
                break
            free[kin.v_idx[out]] = False
        self.nu = nu  # the whole-body velocity of this step (the torso part: what the legs do to the torso)
        qd = np.clip(qd, -self.max_speed, self.max_speed)
        lead = self.cfg.max_lead
        q_cmd = np.clip(self.q_cmd + qd * self.dt, measured - lead, measured + lead)
        self.q_cmd = np.clip(q_cmd, kin.lower, kin.upper)
        return self.q_cmd.copy()

    def _solve(self, q, pos_des, rot_des, lin_vel_des, ang_vel_des, free: np.ndarray) -> np.ndarray:
        cfg, kin = self.cfg, self.kin
        if self.feet0 is None:
            self.reset(q)
        kin.update(q)
        nv = kin.model.nv
        cols = np.diag(free.astype(float))  # held joints: zero columns
        feet_j = np.concatenate([kin.jacobian(f)[:3] for f in kin.feet]) @ cols
        feet_e = np.concatenate([kin.pose(f)[0] for f in kin.feet]) - self.feet0.ravel()
        pos, rot = kin.pose(kin.ee)
        error = pose_error(pos_des, rot_des, pos, rot)
        error = np.concatenate([clamp_norm(error[:3], cfg.max_pos_error), clamp_norm(error[3:], cfg.max_rot_error)])
        ee_t = np.concatenate([lin_vel_des, ang_vel_des]) + np.repeat([cfg.pos_gain, cfg.rot_gain], 3) * error
        tasks = [(feet_j, -cfg.feet_gain * feet_e), (kin.jacobian(kin.ee) @ cols, ee_t),
                 (cols, cfg.posture_gain * self._posture_error(q))]
        nu, null = np.zeros(nv), np.eye(nv)
        for jac, target in tasks:
            projected = jac @ null
            pinv = damped_pinv(projected, cfg.damping, cfg.damping_threshold)
            nu = nu + pinv @ (target - jac @ nu)
            null = null - pinv @ projected
        return nu

    def _posture_error(self, q: np.ndarray) -> np.ndarray:
        """(nv,) the torso twist (body frame) back to the reset height and upright at its current heading
        (the heading is free), and the joints to the default pose."""
        kin = self.kin
        rot = quat_to_rotation(_wxyz(q))
        e = np.zeros(kin.model.nv)
        e[:3] = rot.T @ np.array([0.0, 0.0, self.height0 - q[2]])
        e[3:6] = rot.T @ pin.log3(_rot_z(_yaw(rot)) @ rot.T)  # roll and pitch to zero
        e[kin.v_idx] = self.default - kin.joint_positions(q)
        return e


def _wxyz(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q[3:7]
    return np.array([w, x, y, z])


def _yaw(rot: np.ndarray) -> float:
    return float(np.arctan2(rot[1, 0], rot[0, 0]))


def _rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
