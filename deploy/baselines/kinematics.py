"""Pinocchio's model of a robot description's MJCF, and the MuJoCo -> Pinocchio state maps
(docs/design.md, "Conventions").

MuJoCo's free joint is (position, quaternion w x y z) with the linear velocity in the world frame and the
angular velocity in the body frame; Pinocchio's free flyer is (position, quaternion x y z w) with both
velocities in the body frame. Joints are matched by name (actuator order of the description -> Pinocchio's
q and v indices). Frame Jacobians are LOCAL_WORLD_ALIGNED: rows (linear; angular) of the frame's twist in
world axes, columns Pinocchio's v.

The controllers run one robot or a batch: ``Kinematics.frames`` gathers, per configuration, what they read
(the EE and feet poses and Jacobians, the carried weight's centre of mass and gravity) into stacked arrays,
and the linear algebra below works on a leading batch axis (``damped_pinv`` on (..., m, n)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .. import se3


@dataclass
class Frames:
    """What the controllers read of N configurations, world axes (``Kinematics.frames``)."""

    ee_pos: np.ndarray  # (N, 3)
    ee_rot: np.ndarray  # (N, 3, 3)
    ee_jac: np.ndarray  # (N, 6, nv)
    feet_pos: np.ndarray  # (N, F, 3)
    feet_jac: np.ndarray  # (N, 3F, nv): the feet's linear rows, stacked
    com: np.ndarray | None = None  # (N, 3) centre of mass of the weight the feet carry (``weight_model``)
    com_jac: np.ndarray | None = None  # (N, 3, nv)
    gravity: np.ndarray | None = None  # (N, nv) its generalized gravity g(q)


class Kinematics:
    """One robot's Pinocchio model and data (floating base)."""

    def __init__(self, robot, arm_gravity_compensation: float = 0.0):
        """``arm_gravity_compensation``: the fraction of the arm's weight the simulator cancels (the env's
        ``robot.arm_gravity_compensation``, MuJoCo gravcomp of the arm bodies), left out of ``static_torques``."""
        self.robot = robot
        self.model = pin.buildModelFromMJCF(robot.xml_path)
        self.data = self.model.createData()
        self.weight_model = _weight_model(self.model, robot, arm_gravity_compensation)
        self.weight_data = self.weight_model.createData()
        if self.model.joints[1].shortname() != "JointModelFreeFlyer":
            raise ValueError(f"{robot.name}: the baselines need a floating base (a free joint in {robot.xml_path})")
        joints = [self.model.joints[self.model.getJointId(name)] for name in robot.joint_names]
        self.q_idx = np.array([j.idx_q for j in joints])  # actuator order -> Pinocchio q
        self.v_idx = np.array([j.idx_v for j in joints])  # actuator order -> Pinocchio v
        self.ee = self.model.getFrameId(robot.ee_site)
        self.feet = [self.model.getFrameId(site) for site in robot.foot_sites]
        self.lower, self.upper = np.array(robot.joint_limits).T

    def configuration(self, base_pos, base_quat_wxyz, joint_pos) -> np.ndarray:
        """Pinocchio q (..., nq) of MuJoCo states (joints in actuator order; a leading batch axis or none)."""
        base_pos, quat = np.asarray(base_pos, dtype=float), np.asarray(base_quat_wxyz, dtype=float)
        q = np.zeros(base_pos.shape[:-1] + (self.model.nq,))
        q[..., :3], q[..., 3:6], q[..., 6] = base_pos, quat[..., 1:], quat[..., 0]
        q[..., self.q_idx] = joint_pos
        return q

    def velocity(self, base_quat_wxyz, base_lin_vel_w, base_ang_vel_b, joint_vel) -> np.ndarray:
        """Pinocchio v (..., nv) of MuJoCo states: the base linear velocity to the body frame."""
        quat = se3.normalize(np.asarray(base_quat_wxyz, dtype=float))
        v = np.zeros(quat.shape[:-1] + (self.model.nv,))
        v[..., :3] = se3.quat_apply_inv(quat, np.asarray(base_lin_vel_w, dtype=float))
        v[..., 3:6] = base_ang_vel_b
        v[..., self.v_idx] = joint_vel
        return v

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """Actuator-order joint positions (..., J) of Pinocchio q."""
        return q[..., self.q_idx]

    def frames(self, qs: np.ndarray, weight: bool = False) -> Frames:
        """``Frames`` of configurations qs (N, nq); ``weight``: with the carried weight's CoM and gravity."""
        n, nv, feet = len(qs), self.model.nv, len(self.feet)
        out = Frames(np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 6, nv)), np.zeros((n, feet, 3)),
                     np.zeros((n, 3 * feet, nv)))
        if weight:
            out.com, out.com_jac, out.gravity = np.zeros((n, 3)), np.zeros((n, 3, nv)), np.zeros((n, nv))
        for i, q in enumerate(qs):
            self.update(q)
            out.ee_pos[i], out.ee_rot[i] = self.pose(self.ee)
            out.ee_jac[i] = self.jacobian(self.ee)
            for k, foot in enumerate(self.feet):
                out.feet_pos[i, k] = self.data.oMf[foot].translation
                out.feet_jac[i, 3 * k:3 * k + 3] = self.jacobian(foot)[:3]
            if weight:
                out.com[i], out.com_jac[i] = self.weight_com(q)
                out.gravity[i] = pin.computeGeneralizedGravity(self.weight_model, self.weight_data, q)
        return out

    def static_torques_of(self, frames: Frames) -> np.ndarray:
        """(N, J) ``static_torques`` of ``Frames`` gathered with ``weight`` (on the feet)."""
        return static_balance(frames.gravity, frames.feet_jac, self.v_idx)[1]

    def update(self, q: np.ndarray) -> None:
        """Forward kinematics, frame placements and joint Jacobians at q."""
        pin.computeJointJacobians(self.model, self.data, q)  # includes forward kinematics
        pin.updateFramePlacements(self.model, self.data)

    def pose(self, frame: int) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,), rotation (3, 3)) of a frame in the world, after ``update``."""
        placement = self.data.oMf[frame]
        return placement.translation.copy(), placement.rotation.copy()

    def static_torques(self, q: np.ndarray, contacts: list[int]) -> np.ndarray:
        """Actuator-order joint torques (J,) that hold configuration q still on the ``contacts`` frames, after
        ``update``: static balance g(q) = S^T tau + J_c^T f with the gravity g of ``weight_model``; the contact
        forces f (world axes, 3 per contact) are the least-norm ones that carry the base rows,
            f = (J_c,base^T)^+ g_base,    tau = g_joints - J_c,joints^T f."""
        return self._static_balance(q, contacts)[1]

    def weight_com(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(centre of mass (3,), its Jacobian (3, nv)) of the weight the feet carry (``weight_model``)."""
        jac = pin.jacobianCenterOfMass(self.weight_model, self.weight_data, q)
        return self.weight_data.com[0].copy(), jac

    def static_forces(self, q: np.ndarray, contacts: list[int]) -> np.ndarray:
        """(C, 3) the contact forces (world axes) of ``static_torques``."""
        return self._static_balance(q, contacts)[0]

    def _static_balance(self, q, contacts):
        g = pin.computeGeneralizedGravity(self.weight_model, self.weight_data, q)
        jc = np.concatenate([self.jacobian(c)[:3] for c in contacts])  # (3C, nv)
        forces, tau = static_balance(g[None], jc[None], self.v_idx)
        return forces[0], tau[0]

    def jacobian(self, frame: int) -> np.ndarray:
        """(6, nv) LOCAL_WORLD_ALIGNED Jacobian of a frame, after ``update``."""
        return pin.getFrameJacobian(self.model, self.data, frame, pin.LOCAL_WORLD_ALIGNED)


def _weight_model(model: pin.Model, robot, fraction: float) -> pin.Model:
    """A copy of ``model`` without ``fraction`` of the weight of the bodies the simulator gravity-compensates
    (``robots.spec.compensate_arm_gravity``: the arm base body's subtree). Pinocchio merges bodies without a
    joint into their parent joint's inertia: the arm joints' inertias are scaled by 1 - fraction, and the
    mount bodies between the torso and the first arm joint are taken out of the torso's (mass and centre of
    mass from MuJoCo's model of the same MJCF; only g(q) is computed with it). An EE payload's randomized mass
    is not in the MJCF and keeps its weight, as in the simulator."""
    import mujoco

    out, keep = model.copy(), 1.0 - fraction
    if fraction == 0.0:
        return out
    for name in robot.arm_joints:
        jid = out.getJointId(name)
        inertia = out.inertias[jid]
        out.inertias[jid] = pin.Inertia(keep * inertia.mass, inertia.lever, keep * inertia.inertia)
    mj = mujoco.MjModel.from_xml_path(robot.xml_path)
    data = mujoco.MjData(mj)
    mujoco.mj_forward(mj, data)
    body = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, robot.arm_base_body)
    torso = int(mj.body_parentid[body])
    mounts = [b for b in range(mj.nbody) if _fixed_below(mj, b, body)]  # body itself included
    torso_inertia = out.inertias[1]  # the free flyer's: the torso body frame
    mass, moment = torso_inertia.mass, torso_inertia.mass * torso_inertia.lever
    rot = data.xmat[torso].reshape(3, 3)
    for b in mounts:
        com = rot.T @ (data.xipos[b] - data.xpos[torso])  # in the torso frame
        mass -= fraction * mj.body_mass[b]
        moment -= fraction * mj.body_mass[b] * com
    out.inertias[1] = pin.Inertia(mass, moment / mass, torso_inertia.inertia)
    return out


def _fixed_below(mj, b: int, root: int) -> bool:
    """Whether body ``b`` hangs below ``root`` with no joint on the way (merged into root's parent joint)."""
    while b != root and b > 0:
        if mj.body_jntnum[b] > 0:
            return False
        b = int(mj.body_parentid[b])
    return b == root and mj.body_jntnum[root] == 0


def static_balance(gravity: np.ndarray, contact_jac: np.ndarray, v_idx: np.ndarray):
    """(forces (N, C, 3), joint torques (N, J)) that hold N configurations still: g = S^T tau + J_c^T f with
    the least-norm contact forces that carry the base rows, f = (J_c,base^T)^+ g_base, tau = g_joints -
    J_c,joints^T f (gravity (N, nv), contact_jac (N, 3C, nv) the contacts' linear rows, v_idx the joints' v)."""
    base = np.swapaxes(contact_jac[:, :, :6], 1, 2)  # (N, 6, 3C): base rows of J_c^T
    gram = base @ contact_jac[:, :, :6]
    forces = contact_jac[:, :, :6] @ np.linalg.solve(gram, gravity[:, :6, None])  # (N, 3C, 1)
    tau = gravity[:, v_idx] - (np.swapaxes(contact_jac[:, :, v_idx], 1, 2) @ forces)[..., 0]
    return forces.reshape(len(gravity), -1, 3), tau


def pose_error(pos_des, rot_des, pos, rot) -> np.ndarray:
    """(..., 6) [p_des - p; Log(R_des R^T)]: the world-frame twist that moves (p, R) onto the goal in unit time
    (one pose, or a leading batch axis on all four)."""
    rel = np.asarray(rot_des) @ np.swapaxes(rot, -1, -2)
    log = pin.log3(rel) if rel.ndim == 2 else np.stack([pin.log3(r) for r in rel])
    return np.concatenate([np.asarray(pos_des) - pos, log], axis=-1)


def damped_pinv(jacobian: np.ndarray, damping: float, threshold: float) -> np.ndarray:
    """J^+ = J^T (J J^T + lambda^2 I)^-1 (..., n, m) of J (..., m, n), damped near singular poses only
    (Chiaverini's variable damping; sigma_min the smallest singular value of J, 0 when J has more rows than
    columns): lambda^2 = 0 if sigma_min >= threshold, else (1 - (sigma_min / threshold)^2) damping^2. A zero
    column (a held joint) gives the solution of the Jacobian without it, with a zero there."""
    rows, cols = jacobian.shape[-2:]
    if cols == 0:
        return np.zeros(jacobian.shape[:-2] + (0, rows))
    gram = jacobian @ np.swapaxes(jacobian, -1, -2)  # its eigenvalues are the squared singular values (m <= n)
    if rows <= cols:
        sigma_min = np.sqrt(np.maximum(np.linalg.eigvalsh(gram)[..., 0], 0.0))
    else:
        sigma_min = np.zeros(jacobian.shape[:-2])
    below = 1.0 - np.minimum(sigma_min / threshold, 1.0) ** 2 if threshold > 0 else np.zeros_like(sigma_min)
    lam2 = below * damping ** 2
    return np.swapaxes(np.linalg.solve(gram + lam2[..., None, None] * np.eye(rows), jacobian), -1, -2)


def damped_pinv_solve(jacobian: np.ndarray, target: np.ndarray, damping: float, threshold: float) -> np.ndarray:
    """x (..., n) = J^+ t, the damped least-squares solution of J x = t (``damped_pinv``)."""
    return (damped_pinv(jacobian, damping, threshold) @ np.asarray(target)[..., None])[..., 0]


def clamp_norm(x: np.ndarray, limit: float) -> np.ndarray:
    """x (..., k) scaled down to a norm of at most ``limit`` (along the last axis)."""
    norm = np.linalg.norm(x, axis=-1, keepdims=True)
    return x * np.where(norm > limit, limit / np.maximum(norm, 1e-300), 1.0)
