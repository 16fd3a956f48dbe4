"""The baselines in the torch-free deployment loop (``deploy.sim_loop``, ``play.py --onnx ... --controller``):
a ``deploy.controller.Controller`` whose tick runs a model-based controller on the measured MuJoCo state.

    decoupled  the ONNX is the legs-only policy (trained with ``env.actions.hold_arm``); it moves the legs as
               its own controller would, and the DLS arm IK (``arm_ik``) replaces its arm targets
    wbik       the ONNX only supplies the robot's card (the robot as trained: default pose, gravity
               compensation, control period); the whole-body IK (``wbik``) gives every target

Per tick the EE command is the loop's next waypoint (``set_commands``, task frame T) in world axes, with the
waypoints' own velocity as the feed-forward twist, exactly as the env's ``envs.eval.baselines.ControllerPolicy``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .. import se3
from ..controller import Controller
from .arm_ik import ArmIk
from .kinematics import Kinematics
from .wbik import WholeBodyIk

KINDS = ("decoupled", "wbik")


def waypoint_world(origin, yaw, pos_t, quat_t) -> tuple[np.ndarray, np.ndarray]:
    """The task-frame waypoint (pos_t, quat_t) as a world pose: T sits at ``origin`` [m] with the torso's yaw
    ``yaw`` (one pose or a batch)."""
    return origin + se3.quat_apply(yaw, pos_t), se3.quat_mul(yaw, quat_t)


def waypoint_twist(pos, quat, previous, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(v, w) [m/s, rad/s] (..., 3) that move the previous desired pose (pos, quat) onto this one in dt (zero
    without one; one pose or a batch)."""
    if previous is None:
        return np.zeros(np.shape(pos)), np.zeros(np.shape(pos))
    return (pos - previous[0]) / dt, se3.boxminus(quat, previous[1]) / dt


class BaselineController(Controller):
    """``Controller`` with the tick of a baseline (``kind``: decoupled | wbik)."""

    def __init__(self, onnx_path: str, model: mujoco.MjModel, dt: float, kind: str, ground=None):
        if kind not in KINDS:
            raise ValueError(f"unknown baseline '{kind}'; valid: {list(KINDS)}")
        super().__init__(onnx_path, model, dt, ground=ground)
        if kind == "decoupled" and not self.held.any():
            raise ValueError(f"{onnx_path}: the decoupled baseline needs a legs-only policy (trained with "
                             "env.actions.hold_arm, e.g. the task anymal_d_arm_walk_cpu)")
        self.kind = kind
        self.kin = Kinematics(self.robot, self.card.env["robot"].get("arm_gravity_compensation", 0.0))
        self.ik = (ArmIk if kind == "decoupled" else WholeBodyIk)(self.kin, dt)
        self._previous = None

    def reset_state(self, data: mujoco.MjData | None = None) -> None:
        super().reset_state(data)
        self._previous = None
        if data is not None and hasattr(self, "ik"):
            self.ik.reset(self._configuration(data))

    def _configuration(self, data: mujoco.MjData) -> np.ndarray:
        pos, quat, _, _ = self.base(data)
        return self.kin.configuration(pos, quat, data.qpos[self.qadr])

    def act(self, data: mujoco.MjData) -> np.ndarray:
        """Targets (J,): the legs policy's with the arm IK's arm joints (decoupled), or the whole-body IK's."""
        pos_b, quat_b, lin_w, ang_b = self.base(data)
        _, _, yaw, origin = self.frames(data)
        pos, quat = waypoint_world(origin, yaw, self.waypoint_pos, self.waypoint_quat)  # the desired EE pose
        lin, ang = waypoint_twist(pos, quat, self._previous, self.dt)
        self._previous = (pos, quat)
        q = self.kin.configuration(pos_b, quat_b, data.qpos[self.qadr])
        v = self.kin.velocity(quat_b, lin_w, ang_b, data.qvel[self.dadr])
        if self.kind == "decoupled":
            targets = super().act(data)  # its observation, history, last action (arm: 0) and gait phase
        else:
            targets = data.qpos[self.qadr].copy()
            self.phase = float(np.mod(self.phase + self.gait_freq * self.dt, 1.0))
        targets[self.ik.joints] = self.ik.step(q, v, pos, se3.quat_to_matrix(quat), lin, ang)
        return targets
