"""The decoupled baseline's arm controller: damped least-squares differential IK on the arm Jacobian, from
the measured torso pose, at the policy's control rate (issue 22; the separate arm controllers of the paper's
baselines).

Per control step of dt, with the measured state (q, v) (Pinocchio's, ``kinematics.Kinematics``), the EE pose
(p, R), its desired pose (p_d, R_d) and desired twist (v_d, w_d) in world axes:
    e    = [p_d - p; Log(R_d R^T)], each part clamped to a norm of max_pos_error / max_rot_error
    nu   = [v_d; w_d] + K e                                   twist feed-forward + pose feedback
    nu_a = nu - J_base v_base                                 minus what the measured torso motion does to the EE
    qd   = J_a^T (J_a J_a^T + lambda^2 I)^-1 nu_a             damped least squares on the arm's columns, lambda
                                                              > 0 only near singular poses (sigma_min < threshold);
                                                              a joint at a limit that qd would push beyond is
                                                              held (its column removed, solved again)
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
    """Arm joint targets that move the EE along a desired pose and twist (one robot)."""

    def __init__(self, kinematics: Kinematics, dt: float, cfg: ArmIkCfg = ArmIkCfg()):
        self.kin, self.dt, self.cfg = kinematics, dt, cfg
        robot = kinematics.robot
        self.arm = np.array(robot.joint_indices("arm"))  # actuator-order indices of the arm joints
        self.joints = self.arm  # the joints it gives targets for
        self.arm_v = kinematics.v_idx[self.arm]  # their columns of the Jacobian
        self.lower, self.upper = kinematics.lower[self.arm], kinematics.upper[self.arm]
        self.max_speed = cfg.velocity_scale * np.array(robot.velocity_limits)[self.arm]
        self.gain = np.array([cfg.pos_gain] * 3 + [cfg.rot_gain] * 3)
        self.q_cmd: np.ndarray | None = None

    def reset(self, q: np.ndarray) -> None:
        """Start the commanded joints at the measured ones (of the Pinocchio configuration q)."""
        self.q_cmd = self.kin.joint_positions(q)[self.arm].astype(float)

    def joint_velocity(self, q: np.ndarray, v: np.ndarray, pos_des, rot_des, lin_vel_des, ang_vel_des) -> np.ndarray:
        """qd (n_arm,) before the speed limits: the DLS solution for the feed-forward twist plus feedback,
        less the torso's contribution."""
        kin = self.kin
        kin.update(q)
        pos, rot = kin.pose(kin.ee)
        jac = kin.jacobian(kin.ee)
        error = pose_error(pos_des, rot_des, pos, rot)
        error[:3] = clamp_norm(error[:3], self.cfg.max_pos_error)
        error[3:] = clamp_norm(error[3:], self.cfg.max_rot_error)
        nu = np.concatenate([lin_vel_des, ang_vel_des]) + self.gain * error
        nu_arm = nu - jac[:, :6] @ v[:6]  # the measured torso twist carries the EE too
        return self._solve(jac[:, self.arm_v], nu_arm, self.kin.joint_positions(q)[self.arm])

    def _solve(self, jac: np.ndarray, nu: np.ndarray, joints: np.ndarray) -> np.ndarray:
        """DLS on the joints free to move: a joint at a limit (the commanded one, or the measured if none yet)
        whose solution pushes it further out is held and the rest solved again."""
        at = self.q_cmd if self.q_cmd is not None else joints
        free = np.ones(len(self.arm), dtype=bool)
        qd = np.zeros(len(self.arm))
        for _ in range(len(self.arm)):
            qd[:] = 0.0
            qd[free] = damped_pinv_solve(jac[:, free], nu, self.cfg.damping, self.cfg.damping_threshold)
            out = free & (((at <= self.lower + 1e-9) & (qd < 0)) | ((at >= self.upper - 1e-9) & (qd > 0)))
            if not out.any():
                break
            free &= ~out
        return qd

    def step(self, q: np.ndarray, v: np.ndarray, pos_des, rot_des, lin_vel_des=(0.0, 0.0, 0.0),
             ang_vel_des=(0.0, 0.0, 0.0)) -> np.ndarray:
        """The arm's joint targets (n_arm,) for this control step."""
        measured = self.kin.joint_positions(q)[self.arm]
        if self.q_cmd is None:
            self.reset(q)
        qd = np.clip(self.joint_velocity(q, v, pos_des, rot_des, lin_vel_des, ang_vel_des), -self.max_speed,
                     self.max_speed)
        lead = self.cfg.max_lead
        q_cmd = np.clip(self.q_cmd + qd * self.dt, measured - lead, measured + lead)
        self.q_cmd = np.clip(q_cmd, self.lower, self.upper)
        return self.q_cmd.copy()
