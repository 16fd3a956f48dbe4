"""The decoupled baseline's arm controller: damped least-squares differential IK on the arm Jacobian, from
the measured torso pose, at the policy's control rate (the separate arm controllers of the paper's baselines).

Per control step of dt, with the measured state (q, v) (Pinocchio's, ``kinematics.Kinematics``), the EE pose
(p, R), its desired pose (p_d, R_d) and desired twist (v_d, w_d) in world axes:
    e    = [p_d - p; Log(R_d R^T)], each part clamped to a norm of max_pos_error / max_rot_error
    nu   = [v_d; w_d] + K e                                   twist feed-forward + pose feedback
    nu_a = nu - J_base v_base                                 minus what the measured torso motion does to the EE
    qd   = J_a^T (J_a J_a^T + lambda^2 I)^-1 nu_a             damped least squares on the arm's columns, lambda
                                                              > 0 only near singular poses (sigma_min < threshold);
                                                              a joint at a limit that qd would push beyond is
                                                              held (its column zeroed, solved again)
    qd   <- clip(qd, +-velocity limits)
    q_c  <- clip(q_c + qd dt, limits, q_measured +- max_lead)  the commanded arm joints, integrated
The commanded joints q_c are the arm's position targets for the same PD drives the policy uses; integrating
them (not restarting from the measured joints every step) removes the PD drives' steady-state lag, and
``max_lead`` bounds how far they run ahead of the measured joints (anti-windup when the goal is out of
reach or the arm is blocked). It compensates the torso motion it measures and nothing more: no model of the
legs, no dynamics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import Kinematics, clamp_norm, damped_pinv_solve, pose_error


@dataclass(frozen=True)
class ArmIkCfg:
    damping: float = 0.05  # lambda at a singular pose [m, rad]: bounded joint speeds there
    damping_threshold: float = 0.04  # damping grows as the arm Jacobian's smallest singular value falls below this
    pos_gain: float = 4.0  # [1/s] feedback on the EE position error
    rot_gain: float = 4.0  # [1/s] feedback on the EE orientation error
    max_lead: float = 0.3  # [rad] largest |q_c - q_measured| per joint
    max_pos_error: float = 0.1  # [m] the feedback sees at most this position error (a far goal = a direction)
    max_rot_error: float = 0.5  # [rad] ... and this orientation error
    velocity_scale: float = 1.0  # joint speeds up to this fraction of the description's velocity limits


class ArmIk:
    """Arm joint targets that move the EE along a desired pose and twist, for ``num`` robots at once (inputs
    with a leading batch axis; one robot's unbatched inputs give unbatched targets)."""

    def __init__(self, kinematics: Kinematics, dt: float, cfg: ArmIkCfg = ArmIkCfg(), num: int = 1):
        self.kin, self.dt, self.cfg = kinematics, dt, cfg
        robot = kinematics.robot
        self.arm = np.array(robot.joint_indices("arm"))  # actuator-order indices of the arm joints
        self.joints = self.arm  # the joints it gives targets for
        self.arm_v = kinematics.v_idx[self.arm]  # their columns of the Jacobian
        self.lower, self.upper = kinematics.lower[self.arm], kinematics.upper[self.arm]
        self.max_speed = cfg.velocity_scale * np.array(robot.velocity_limits)[self.arm]
        self.gain = np.array([cfg.pos_gain] * 3 + [cfg.rot_gain] * 3)
        self.q_cmd = np.zeros((num, len(self.arm)))  # commanded arm joints, per robot
        self.started = np.zeros(num, dtype=bool)  # whether q_cmd is set (else: from the measured joints)

    def reset(self, q: np.ndarray, ids=None) -> None:
        """Start the commanded joints at the measured ones (of Pinocchio configurations q (n, nq) of the robots
        ``ids``; default all)."""
        ids = slice(None) if ids is None else ids
        self.q_cmd[ids] = self.kin.joint_positions(np.atleast_2d(q))[:, self.arm]
        self.started[ids] = True

    def joint_velocity(self, q: np.ndarray, v: np.ndarray, pos_des, rot_des, lin_vel_des, ang_vel_des) -> np.ndarray:
        """qd (N, n_arm) before the speed limits: the DLS solution for the feed-forward twist plus feedback,
        less the torso's contribution (unbatched inputs: (n_arm,))."""
        single = np.ndim(q) == 1
        q, v = np.atleast_2d(q), np.atleast_2d(v)
        n, frames = len(q), self.kin.frames(q)
        error = pose_error(np.broadcast_to(pos_des, (n, 3)), np.broadcast_to(rot_des, (n, 3, 3)), frames.ee_pos,
                           frames.ee_rot)
        error = np.concatenate([clamp_norm(error[:, :3], self.cfg.max_pos_error),
                                clamp_norm(error[:, 3:], self.cfg.max_rot_error)], axis=1)
        nu = np.concatenate([np.broadcast_to(lin_vel_des, (n, 3)), np.broadcast_to(ang_vel_des, (n, 3))], axis=1)
        nu = nu + self.gain * error
        nu_arm = nu - (frames.ee_jac[:, :, :6] @ v[:, :6, None])[..., 0]  # the measured torso twist carries the EE too
        at = np.where(self.started[:, None], self.q_cmd, self.kin.joint_positions(q)[:, self.arm])
        qd = self._solve(frames.ee_jac[:, :, self.arm_v], nu_arm, at)
        return qd[0] if single else qd

    def _solve(self, jac: np.ndarray, nu: np.ndarray, at: np.ndarray) -> np.ndarray:
        """DLS on the joints free to move: a joint at a limit (``at``: the commanded one, or the measured if
        none yet) whose solution pushes it further out is held (its column zeroed) and the rest solved again."""
        free = np.ones(at.shape, dtype=bool)
        qd, active = np.zeros(at.shape), np.ones(len(at), dtype=bool)
        for _ in range(len(self.arm)):
            ids = np.flatnonzero(active)
            qd[ids] = damped_pinv_solve(jac[ids] * free[ids, None, :], nu[ids], self.cfg.damping,
                                        self.cfg.damping_threshold)
            out = active[:, None] & free & (((at <= self.lower + 1e-9) & (qd < 0)) | ((at >= self.upper - 1e-9) & (qd > 0)))
            active = out.any(axis=1)
            if not active.any():
                break
            free &= ~out
        return qd

    def step(self, q: np.ndarray, v: np.ndarray, pos_des, rot_des, lin_vel_des=(0.0, 0.0, 0.0),
             ang_vel_des=(0.0, 0.0, 0.0)) -> np.ndarray:
        """The arm's joint targets (N, n_arm) for this control step (unbatched inputs: (n_arm,))."""
        single = np.ndim(q) == 1
        q = np.atleast_2d(q)
        if not self.started.all():
            self.reset(q[~self.started], np.flatnonzero(~self.started))
        measured = self.kin.joint_positions(q)[:, self.arm]
        qd = np.clip(np.atleast_2d(self.joint_velocity(q, v, pos_des, rot_des, lin_vel_des, ang_vel_des)),
                     -self.max_speed, self.max_speed)
        lead = self.cfg.max_lead
        q_cmd = np.clip(self.q_cmd + qd * self.dt, measured - lead, measured + lead)
        self.q_cmd = np.clip(q_cmd, self.lower, self.upper)
        return self.q_cmd[0].copy() if single else self.q_cmd.copy()
