"""Model-based controllers (``deploy.baselines``, torch-free) as policies of the evaluation env.

One controller drives the env's batch of robots; per control step it reads the env's measured state and the step's EE
command -- the waypoint the env's twist command moves to (``commands.ee.waypoint_pos/quat``, task frame T)
-- in world axes, with the waypoints' own velocity as the feed-forward twist, and returns joint targets.
They become the actions the env's action mapping turns into exactly those targets
(``JointOffsetAction.actions_for``), so the env, its suites, starts, falls and metrics are the policy's.
A robot's controller state restarts when its env does (episode length 0).

The decoupled baseline's legs are a policy trained with the arm held (``env.actions.hold_arm``) that
observes no arm joint (the task anymal_d_arm_walk_cpu); its env is built from its own task (its
observations), with the arm released, and its arm outputs are replaced by the controller's.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import torch

from deploy import se3
from deploy.baselines.kinematics import Kinematics
from deploy.baselines.loop import waypoint_twist, waypoint_world


class ControllerPolicy:
    """``policy(obs) -> actions`` for the evaluation rollout, from a batched model-based controller."""

    def __init__(self, env, make: Callable, legs: Callable | None = None):
        """``make(kinematics, dt, num=N)`` builds a controller of N robots with ``joints`` (the actuator-order
        joints it drives), ``reset(q, ids)`` and ``step(q, v, pos, rot, lin_vel, ang_vel) -> targets`` of those
        joints (inputs with a leading batch axis); ``legs`` (a policy on the observations), if given, moves
        every other joint (the decoupled baseline); else they hold their measured positions."""
        self.env, self.legs = env, legs
        self.kin = Kinematics(env.robot_desc, env.cfg.robot.arm_gravity_compensation)
        self.controller = make(self.kin, env.step_dt, num=env.num_envs)
        self._previous: tuple | None = None  # last step's desired poses (world), to difference into twists

    def desired(self) -> tuple[np.ndarray, np.ndarray]:
        """(positions (N, 3), quaternions (N, 4)) of the next waypoint in world axes."""
        robot, ee = self.env.robot, self.env.commands.ee
        return waypoint_world(robot.task_origin_w.double().numpy(), robot.yaw_quat_w.double().numpy(),
                              ee.waypoint_pos.double().numpy(), ee.waypoint_quat.double().numpy())

    def __call__(self, obs) -> torch.Tensor:
        env, robot = self.env, self.env.robot
        pos, quat = self.desired()
        restart = (env.episode_length == 0).numpy()
        state = {k: getattr(robot, k).double().numpy() for k in
                 ("base_pos_w", "base_quat_w", "base_lin_vel_w", "base_ang_vel_b", "joint_pos", "joint_vel")}
        targets = robot.joint_pos.double().numpy().copy()
        if self.legs is not None:
            targets = env.action.targets(self.legs(obs), robot.joint_pos).double().numpy()
        q = self.kin.configuration(state["base_pos_w"], state["base_quat_w"], state["joint_pos"])
        v = self.kin.velocity(state["base_quat_w"], state["base_lin_vel_w"], state["base_ang_vel_b"],
                              state["joint_vel"])
        if restart.any():
            self.controller.reset(q[restart], np.flatnonzero(restart))
        lin, ang = waypoint_twist(pos, quat, self._previous, env.step_dt)  # the waypoints' velocity
        lin[restart], ang[restart] = 0.0, 0.0  # a restarted env has no previous waypoint
        self._previous = (pos, quat)
        targets[:, self.controller.joints] = self.controller.step(q, v, pos, se3.quat_to_matrix(quat), lin, ang)
        targets = torch.as_tensor(targets, dtype=robot.joint_pos.dtype)
        return env.action.actions_for(targets, robot.joint_pos)
