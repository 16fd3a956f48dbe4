"""The model-based whole-body baseline (standing): whole-body differential IK on Pinocchio producing all
joint targets at the control rate -- the simplest honest stand-in for the paper's whole-body MPC row
(docs/design.md, "Controller comparison"; what each part fixes: docs/experiments/whole_body_ik.md).

Per control step of dt, from the measured state (q, v) with the velocity variables nu = Pinocchio's v (torso
twist 6 + joints), four tasks in strict priority (each solved in the null space of those above it):
  1. feet:    J_c nu = 0                          every foot stays where it stands (12 rows; no position
                                                   feedback: friction does not let the robot correct a foot)
  2. balance: J_com,xy nu = K_c (c_feet - c)_xy   the centre of mass of the weight the feet carry over the
                                                   feet's centroid (2 rows)
  3. EE:      J_ee nu = [v_d; w_d] + K e_ee        twist feed-forward + clamped pose feedback (6 rows)
  4. posture: nu = K_p [e_torso; q_default - q]    torso to the robot's nominal height and upright (heading
                                                   free), joints to the default pose (a weak regulariser of
                                                   what is left)
with the level solutions  nu_k = nu_k-1 + (J_k N_k-1)^+ (t_k - J_k nu_k-1),  N_k = N_k-1 - (J_k N_k-1)^+ J_k N_k-1,
where below the feet A^+ = W^-1/2 (A W^-1/2)^# is the W-weighted pseudo-inverse (least nu^T W nu; # damped
near singular poses), W = diag(body_weight on the torso twist and the leg joints, 1 on the arm joints): the arm
does what it can and the body moves for the rest. A joint at a limit that nu would push beyond is held (its
column zeroed, solved again). The joint part of nu is clipped to the velocity limits and integrated into the
commanded joints q_c, within max_lead of the measured ones for the arm (as ``arm_ik``) and the smaller
max_leg_lead for the legs (closed chains through the ground: commands integrated open-loop there wind up into
internal forces); the torso part of nu is what the legs' joint motion does to the torso while the feet stay.
The position targets add the static torques of the measured pose through the drives' stiffness,
q_target = q_c + tau_static / k_p (``Kinematics.static_torques``: gravity carried by least-norm foot forces),
so the drives carry the robot's weight without first lagging behind their targets.

What it leaves out, said plainly: no dynamics beyond that static feed-forward (no inertia, no contact-force
optimisation or friction cones, no balance beyond kinematics: the torso only moves as far as the stance
allows), no stepping (standing only), and the PD drives' tracking is trusted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import se3
from .kinematics import Kinematics, clamp_norm, damped_pinv, pose_error


@dataclass(frozen=True)
class WbikCfg:
    # gains, weights and leads chosen on the standing linear runs at 0.1 m/s (docs/experiments/whole_body_ik.md)
    pos_gain: float = 2.0  # [1/s] EE position feedback
    rot_gain: float = 2.0  # [1/s] EE orientation feedback
    posture_gain: float = 1.0  # [1/s] torso and joints back to their reference
    com_gain: float | None = 2.0  # [1/s] the centre of mass over the feet (None: no balance task)
    com_margin: float = 0.02  # [m] how far from the feet's centroid the centre of mass may be before it is moved
    max_pos_error: float = 0.1  # [m]
    max_rot_error: float = 0.5  # [rad]
    damping: float = 0.05  # lambda at a singular pose
    damping_threshold: float = 0.001  # on the weighted Jacobian, whose body columns are scaled by
    #   body_weight^-1/2 (0.03): at 0.01 the damping took the body's whole share and a goal beyond the arm's
    #   reach was never approached (tests/deploy/baselines/test_wbik.py)
    max_lead: float = 0.3  # [rad] arm joints
    max_leg_lead: float = 0.05  # [rad] leg joints (closed chains through the ground: a small wind-up bound)
    velocity_scale: float = 1.0
    gravity_feedforward: bool = True  # add tau_static / k_p to the targets
    body_weight: float = 1000.0  # cost of torso and leg motion in the weighted pseudo-inverse (arm joints: 1)


class WholeBodyIk:
    """All joint targets (actuator order) that keep the feet and move the EE, for ``num`` robots at once
    (inputs with a leading batch axis; one robot's unbatched inputs give unbatched targets)."""

    def __init__(self, kinematics: Kinematics, dt: float, cfg: WbikCfg = WbikCfg(), num: int = 1):
        self.kin, self.dt, self.cfg = kinematics, dt, cfg
        robot = kinematics.robot
        self.joints = np.arange(robot.num_joints)  # the actuator-order joints it gives targets for: all
        self.default = np.array(robot.default_joint_pos)
        self.max_speed = cfg.velocity_scale * np.array(robot.velocity_limits)
        self.kp = np.array(robot.kp)
        self.legs = np.isin(np.arange(robot.num_joints), robot.joint_indices("legs"))
        w = np.ones(kinematics.model.nv)  # W^-1/2 of the weighted pseudo-inverse, per velocity variable
        w[:6] = w[kinematics.v_idx[self.legs]] = cfg.body_weight ** -0.5
        self.w_inv_sqrt = w
        self.height0 = float(robot.nominal_base_height)  # [m] the torso height it holds: the robot's nominal one
        self.q_cmd = np.zeros((num, robot.num_joints))  # commanded joints (actuator order), per robot
        self.started = np.zeros(num, dtype=bool)  # whether q_cmd is set (else: from the measured joints)
        self.nu = np.zeros((num, kinematics.model.nv))  # the whole-body velocity of the last step

    def reset(self, q: np.ndarray, ids=None) -> None:
        """Commanded joints from the measured ones of q ((n, nq) of the robots ``ids``; default all)."""
        ids = slice(None) if ids is None else ids
        self.q_cmd[ids] = self.kin.joint_positions(np.atleast_2d(q))
        self.started[ids] = True

    def step(self, q: np.ndarray, v: np.ndarray | None, pos_des, rot_des, lin_vel_des=(0.0, 0.0, 0.0),
             ang_vel_des=(0.0, 0.0, 0.0)):
        """The joint targets (N, J) of this control step (``v``, the measured velocity, is not used: the feet
        task anchors the torso)."""
        single = np.ndim(q) == 1
        q = np.atleast_2d(q)
        n, kin = len(q), self.kin
        if not self.started.all():
            self.reset(q[~self.started], np.flatnonzero(~self.started))
        measured = kin.joint_positions(q)
        frames = kin.frames(q, weight=True)
        pos_des, lin_vel_des, ang_vel_des = (np.broadcast_to(x, (n, 3)) for x in (pos_des, lin_vel_des, ang_vel_des))
        tasks = self._tasks(q, frames, pos_des, np.broadcast_to(rot_des, (n, 3, 3)), lin_vel_des, ang_vel_des)
        free = np.ones((n, kin.model.nv), dtype=bool)
        nu, active = np.zeros((n, kin.model.nv)), np.ones(n, dtype=bool)
        for _ in range(len(self.joints)):  # hold the joints that nu pushes beyond a limit, solve those again
            ids = np.flatnonzero(active)
            nu[ids] = self._hierarchy([(jac[ids], target[ids]) for jac, target in tasks], free[ids])
            qd = nu[:, kin.v_idx]
            out = active[:, None] & (((self.q_cmd <= kin.lower + 1e-9) & (qd < 0)) |
                                     ((self.q_cmd >= kin.upper - 1e-9) & (qd > 0)))
            active = out.any(axis=1)
            if not active.any():
                break
            held = free[:, kin.v_idx]
            held[out] = False
            free[:, kin.v_idx] = held
        self.nu = nu  # the torso part: what the legs' joint motion does to the torso while the feet stay
        qd = np.clip(qd, -self.max_speed, self.max_speed)
        lead = np.where(self.legs, self.cfg.max_leg_lead, self.cfg.max_lead)
        q_cmd = np.clip(self.q_cmd + qd * self.dt, measured - lead, measured + lead)
        self.q_cmd = np.clip(q_cmd, kin.lower, kin.upper)
        targets = self.q_cmd.copy()
        if self.cfg.gravity_feedforward:
            targets = np.clip(targets + kin.static_torques_of(frames) / self.kp, kin.lower, kin.upper)
        return targets[0] if single else targets

    def _tasks(self, q, frames, pos_des, rot_des, lin_vel_des, ang_vel_des) -> list:
        """[(Jacobian (N, m, nv), target (N, m))] of the four levels, highest priority first."""
        cfg, n, nv = self.cfg, len(q), self.kin.model.nv
        error = pose_error(pos_des, rot_des, frames.ee_pos, frames.ee_rot)
        error = np.concatenate([clamp_norm(error[:, :3], cfg.max_pos_error),
                                clamp_norm(error[:, 3:], cfg.max_rot_error)], axis=1)
        ee_target = np.concatenate([lin_vel_des, ang_vel_des], axis=1) + np.repeat([cfg.pos_gain, cfg.rot_gain], 3) * error
        tasks = [(frames.feet_jac, np.zeros(frames.feet_jac.shape[:2]))]
        if cfg.com_gain is not None:
            offset = (frames.feet_pos.mean(axis=1) - frames.com)[:, :2]  # corrected beyond a dead band only:
            excess = offset - clamp_norm(offset, cfg.com_margin)  # the stance's own CoM is not centred
            tasks.append((frames.com_jac[:, :2], cfg.com_gain * excess))
        posture = np.broadcast_to(np.eye(nv), (n, nv, nv))
        return tasks + [(frames.ee_jac, ee_target), (posture, cfg.posture_gain * self._posture_error(q))]

    def _hierarchy(self, tasks: list, free: np.ndarray) -> np.ndarray:
        """nu (n, nv) of the prioritised tasks with the held joints' columns zeroed (``free`` (n, nv))."""
        cfg, nv = self.cfg, self.kin.model.nv
        cols = free[:, None, :].astype(float)
        nu, null = np.zeros((len(free), nv)), np.broadcast_to(np.eye(nv), (len(free), nv, nv))
        for level, (jac, target) in enumerate(tasks):
            jac = jac * cols
            projected = jac @ null
            w = self.w_inv_sqrt if level > 0 else np.ones(nv)  # the feet: exact, unweighted
            pinv = w[:, None] * damped_pinv(projected * w, cfg.damping, cfg.damping_threshold)
            nu = nu + (pinv @ (target - (jac @ nu[..., None])[..., 0])[..., None])[..., 0]
            null = null - pinv @ projected
        return nu

    def _posture_error(self, q: np.ndarray) -> np.ndarray:
        """(N, nv) the torso twist (body frame) to the nominal height and upright at its current heading
        (the heading is free), and the joints to the default pose."""
        kin = self.kin
        quat = se3.normalize(q[:, [6, 3, 4, 5]])  # Pinocchio's x y z w -> w x y z
        e = np.zeros((len(q), kin.model.nv))
        up = np.zeros((len(q), 3))
        up[:, 2] = self.height0 - q[:, 2]
        e[:, :3] = se3.quat_apply_inv(quat, up)
        e[:, 3:6] = se3.quat_apply_inv(quat, se3.boxminus(se3.yaw_quat(quat), quat))  # roll and pitch to zero
        e[:, kin.v_idx] = self.default - kin.joint_positions(q)
        return e
