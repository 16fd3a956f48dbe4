"""The model-based whole-body baseline (standing): whole-body differential IK on Pinocchio producing all
joint targets at the control rate -- the simplest honest stand-in for the paper's whole-body MPC row.

Per control step of dt, from the measured state (q, v) with the velocity variables nu = Pinocchio's v (torso
twist 6 + joints), four tasks in strict priority (each solved in the null space of those above it):
  1. feet:    J_c nu = 0                                every foot stays where it stands (12 rows). No position
                                                         feedback: on a floating base a foot error could only be
                                                         "fixed" by moving the whole robot, which friction does
                                                         not allow (measured: feedback on the reset positions
                                                         kept the EE ~10 cm off a standing path)
  2. balance: J_com,xy nu = K_c (c_feet - c)_xy           the centre of mass of the weight the feet carry over
                                                         the feet's centroid (2 rows; without it the IK leans
                                                         the torso to reach and the robot tips over: 16 of 16
                                                         workspace-sweep approaches fell)
  3. EE:      J_ee nu = [v_d; w_d] + K e_ee              twist feed-forward + clamped pose feedback (6 rows)
  4. posture: nu = K_p [e_torso; q_default - q]          torso to the robot's nominal height and upright (heading
                                                         free), joints to the default pose (a weak regulariser
                                                         of what is left)
with the level solutions  nu_k = nu_k-1 + (J_k N_k-1)^+ (t_k - J_k nu_k-1),  N_k = N_k-1 - (J_k N_k-1)^+ J_k N_k-1,
where below the feet A^+ = W^-1/2 (A W^-1/2)^# is the W-weighted pseudo-inverse (least nu^T W nu; # damped
near singular poses), W = diag(body_weight on the torso twist and the leg joints, 1 on the arm joints): the arm
does what it can and the body moves for the rest. (With W = I the least-norm solution moves the EE mostly by
turning the torso -- its lever arm is long -- which the legs' PD drives realise slowly: measured, the EE
stayed ~9 cm off a standing linear path.) A joint at a limit that nu would push beyond is held (its column
removed, solved again). The joint part of nu is clipped to the velocity limits and integrated into the
commanded joints q_c, within max_lead of the measured ones for the arm (as ``arm_ik``) and the smaller
max_leg_lead for the legs (closed chains through the ground: commands integrated open-loop there wind up into
internal forces -- measured: leads of 0.3 rad on most leg joints with the arm's bound); the torso part of nu
is what the legs' joint motion does to the torso while the feet stay. The position targets add the static
torques of the measured pose through the drives' stiffness, q_target = q_c + tau_static / k_p
(``Kinematics.static_torques``: gravity carried by least-norm foot forces): without it the PD drives only push
once they lag, the torso sags and the integrated targets run ahead of the joints until the stance oscillates
(measured: 4 of 4 standing runs fell within 4 s).

What it leaves out, said plainly: no dynamics beyond that static feed-forward (no inertia, no contact-force
optimisation or friction cones, no balance beyond kinematics: the torso only moves as far as the stance
allows), no stepping (standing only), and the PD drives' tracking is trusted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .kinematics import Kinematics, clamp_norm, damped_pinv, pose_error, quat_to_rotation


@dataclass(frozen=True)
class WbikCfg:
    # gains, weights and leads chosen on the standing linear runs at 0.1 m/s (3 starts x 3 axes, dr mean):
    # unweighted, gains 4 and leg lead 0.1: 6.3 cm; body weight 1000, gains 2, leg lead 0.05: 0.8 cm (issue 22 note)
    pos_gain: float = 2.0  # [1/s] EE position feedback
    rot_gain: float = 2.0  # [1/s] EE orientation feedback
    posture_gain: float = 1.0  # [1/s] torso and joints back to their reference
    com_gain: float | None = 2.0  # [1/s] the centre of mass over the feet (None: no balance task)
    com_margin: float = 0.02  # [m] how far from the feet's centroid the centre of mass may be before it is moved
    #   (workspace sweep, 4 starts: margin 0.05: 2/4 falls, 8.4 cm; 0.02: 1/4, 5.4 cm; 0 (gain 4): 0/4, 11.6 cm)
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
    """All joint targets (actuator order) that keep the feet and move the EE (one robot)."""

    def __init__(self, kinematics: Kinematics, dt: float, cfg: WbikCfg = WbikCfg()):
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
        self.q_cmd: np.ndarray | None = None  # commanded joints (actuator order)
        self.height0: float | None = None  # [m] the torso height it holds: the robot's nominal one
        self.nu = np.zeros(kinematics.model.nv)

    def reset(self, q: np.ndarray) -> None:
        """Hold the torso at its nominal height; joints commanded from the measured ones."""
        kin = self.kin
        self.height0 = float(kin.robot.nominal_base_height)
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
        lead = np.where(self.legs, self.cfg.max_leg_lead, self.cfg.max_lead)
        q_cmd = np.clip(self.q_cmd + qd * self.dt, measured - lead, measured + lead)
        self.q_cmd = np.clip(q_cmd, kin.lower, kin.upper)
        if not self.cfg.gravity_feedforward:
            return self.q_cmd.copy()
        feedforward = kin.static_torques(q, kin.feet) / self.kp  # kinematics still at q (``_solve``)
        return np.clip(self.q_cmd + feedforward, kin.lower, kin.upper)

    def _solve(self, q, pos_des, rot_des, lin_vel_des, ang_vel_des, free: np.ndarray) -> np.ndarray:
        cfg, kin = self.cfg, self.kin
        if self.height0 is None:
            self.reset(q)
        kin.update(q)
        nv = kin.model.nv
        cols = free.astype(float)  # held joints: zero columns (a column mask, broadcast)
        feet_j = np.concatenate([kin.jacobian(f)[:3] for f in kin.feet]) * cols
        pos, rot = kin.pose(kin.ee)
        error = pose_error(pos_des, rot_des, pos, rot)
        error = np.concatenate([clamp_norm(error[:3], cfg.max_pos_error), clamp_norm(error[3:], cfg.max_rot_error)])
        ee_t = np.concatenate([lin_vel_des, ang_vel_des]) + np.repeat([cfg.pos_gain, cfg.rot_gain], 3) * error
        tasks = [(feet_j, np.zeros(len(feet_j)))]
        if cfg.com_gain is not None:
            com, com_j = kin.weight_com(q)
            centroid = np.mean([kin.pose(f)[0] for f in kin.feet], axis=0)
            offset = (centroid - com)[:2]  # corrected beyond a dead band only: the stance's own CoM is not centred
            excess = offset - clamp_norm(offset, cfg.com_margin)
            tasks.append((com_j[:2] * cols, cfg.com_gain * excess))
        tasks += [(kin.jacobian(kin.ee) * cols, ee_t), (np.diag(cols), cfg.posture_gain * self._posture_error(q))]
        nu, null = np.zeros(nv), np.eye(nv)
        for level, (jac, target) in enumerate(tasks):
            projected = jac @ null
            w = self.w_inv_sqrt if level > 0 else np.ones(nv)  # the feet: exact, unweighted
            pinv = w[:, None] * damped_pinv(projected * w, cfg.damping, cfg.damping_threshold)
            nu = nu + pinv @ (target - jac @ nu)
            null = null - pinv @ projected
        return nu

    def _posture_error(self, q: np.ndarray) -> np.ndarray:
        """(nv,) the torso twist (body frame) to the nominal height and upright at its current heading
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
