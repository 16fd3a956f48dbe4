"""Pinocchio's model of a robot description's MJCF, and the MuJoCo -> Pinocchio state maps (SPEC 2).

MuJoCo's free joint is (position, quaternion w x y z) with the linear velocity in the world frame and the
angular velocity in the body frame; Pinocchio's free flyer is (position, quaternion x y z w) with both
velocities in the body frame. Joints are matched by name (actuator order of the description -> Pinocchio's
q and v indices). Frame Jacobians are LOCAL_WORLD_ALIGNED: rows (linear; angular) of the frame's twist in
world axes, columns Pinocchio's v.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class Kinematics:
    """One robot's Pinocchio model and data (floating base)."""

    def __init__(self, robot):
        self.robot = robot
        self.model = pin.buildModelFromMJCF(robot.xml_path)
        self.data = self.model.createData()
        if self.model.joints[1].shortname() != "JointModelFreeFlyer":
            raise ValueError(f"{robot.name}: the baselines need a floating base (a free joint in {robot.xml_path})")
        joints = [self.model.joints[self.model.getJointId(name)] for name in robot.joint_names]
        self.q_idx = np.array([j.idx_q for j in joints])  # actuator order -> Pinocchio q
        self.v_idx = np.array([j.idx_v for j in joints])  # actuator order -> Pinocchio v
        self.ee = self.model.getFrameId(robot.ee_site)
        self.feet = [self.model.getFrameId(site) for site in robot.foot_sites]
        self.lower, self.upper = np.array(robot.joint_limits).T

    def configuration(self, base_pos, base_quat_wxyz, joint_pos) -> np.ndarray:
        """Pinocchio q of a MuJoCo state (joints in actuator order)."""
        q = np.zeros(self.model.nq)
        w, x, y, z = base_quat_wxyz
        q[:7] = [*base_pos, x, y, z, w]
        q[self.q_idx] = joint_pos
        return q

    def velocity(self, base_quat_wxyz, base_lin_vel_w, base_ang_vel_b, joint_vel) -> np.ndarray:
        """Pinocchio v of a MuJoCo state: the base linear velocity to the body frame."""
        v = np.zeros(self.model.nv)
        v[:3] = quat_to_rotation(base_quat_wxyz).T @ np.asarray(base_lin_vel_w)
        v[3:6] = base_ang_vel_b
        v[self.v_idx] = joint_vel
        return v

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """Actuator-order joint positions of a Pinocchio q."""
        return q[self.q_idx]

    def update(self, q: np.ndarray) -> None:
        """Forward kinematics, frame placements and joint Jacobians at q."""
        pin.computeJointJacobians(self.model, self.data, q)  # includes forward kinematics
        pin.updateFramePlacements(self.model, self.data)

    def pose(self, frame: int) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,), rotation (3, 3)) of a frame in the world, after ``update``."""
        placement = self.data.oMf[frame]
        return placement.translation.copy(), placement.rotation.copy()

    def jacobian(self, frame: int) -> np.ndarray:
        """(6, nv) LOCAL_WORLD_ALIGNED Jacobian of a frame, after ``update``."""
        return pin.getFrameJacobian(self.model, self.data, frame, pin.LOCAL_WORLD_ALIGNED)


def quat_to_rotation(quat_wxyz) -> np.ndarray:
    w, x, y, z = quat_wxyz
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()


def pose_error(pos_des, rot_des, pos, rot) -> np.ndarray:
    """(6,) [p_des - p; Log(R_des R^T)]: the world-frame twist that moves (p, R) onto the goal in unit time."""
    return np.concatenate([np.asarray(pos_des) - pos, pin.log3(rot_des @ rot.T)])


def damped_pinv(jacobian: np.ndarray, damping: float, threshold: float) -> np.ndarray:
    """J^+ = J^T (J J^T + lambda^2 I)^-1 (n, m) of J (m, n), damped near singular poses only (Chiaverini's
    variable damping; sigma_min the smallest singular value of J, 0 when J has more rows than columns):
    lambda^2 = 0 if sigma_min >= threshold, else (1 - (sigma_min / threshold)^2) damping^2."""
    rows, cols = jacobian.shape
    if cols == 0:
        return np.zeros((0, rows))
    sigma_min = np.linalg.svd(jacobian, compute_uv=False)[-1] if rows <= cols else 0.0
    lam2 = 0.0 if sigma_min >= threshold else (1.0 - (sigma_min / threshold) ** 2) * damping ** 2
    return np.linalg.solve(jacobian @ jacobian.T + lam2 * np.eye(rows), jacobian).T


def damped_pinv_solve(jacobian: np.ndarray, target: np.ndarray, damping: float, threshold: float) -> np.ndarray:
    """x = J^+ t, the damped least-squares solution of J x = t (``damped_pinv``)."""
    return damped_pinv(jacobian, damping, threshold) @ target


def clamp_norm(x: np.ndarray, limit: float) -> np.ndarray:
    """x scaled down to a norm of at most ``limit``."""
    norm = np.linalg.norm(x)
    return x * (limit / norm) if norm > limit else x
