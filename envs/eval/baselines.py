"""Model-based controllers (``deploy.baselines``, torch-free) as policies of the evaluation env (issue 22).

Each env gets its own controller; per control step it reads the env's measured state and the step's EE
command -- the waypoint the env's twist command moves to (``commands.ee.waypoint_pos/quat``, task frame T)
-- in world axes, with the waypoints' own velocity as the feed-forward twist, and returns joint targets.
They become the actions the env's action mapping turns into exactly those targets
(``JointOffsetAction.actions_for``), so the env, its suites, starts, falls and metrics are the policy's.
A controller restarts when its env does (episode length 0).

The decoupled baseline's legs are a policy trained with the arm held (``env.actions.hold_arm``) that
observes no arm joint (the task anymal_d_arm_walk_cpu); its env is built from its own task (its
observations), with the arm released, and its arm outputs are replaced by the controller's.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import torch

from deploy import se3
from deploy.baselines.kinematics import Kinematics, quat_to_rotation
from deploy.baselines.loop import waypoint_twist


class ControllerPolicy:
    """``policy(obs) -> actions`` for the evaluation rollout, from one model-based controller per env."""

    def __init__(self, env, make: Callable, legs: Callable | None = None):
        """``make(kinematics, dt)`` builds a controller with ``joints`` (the actuator-order joints it drives),
        ``reset(q)`` and ``step(q, v, pos, rot, lin_vel, ang_vel) -> targets`` of those joints; ``legs`` (a
        policy on the observations), if given, moves every other joint (the decoupled baseline); else they
        hold their measured positions."""
        self.env, self.legs = env, legs
        self.kin = Kinematics(env.robot_desc, env.cfg.robot.arm_gravity_compensation)
        self.controllers = [make(self.kin, env.step_dt) for _ in range(env.num_envs)]
        self._previous: list = [None] * env.num_envs  # per env: last step's desired pose (world), None: restart

    def desired(self) -> tuple[np.ndarray, np.ndarray]:
        """(positions (N, 3), quaternions (N, 4)) of the next waypoint in world axes."""
        robot, ee = self.env.robot, self.env.commands.ee
        yaw = robot.yaw_quat_w.double().numpy()
        pos = robot.task_origin_w.double().numpy() + se3.quat_apply(yaw, ee.waypoint_pos.double().numpy())
        return pos, se3.quat_mul(yaw, ee.waypoint_quat.double().numpy())

    def __call__(self, obs) -> torch.Tensor:
        env, robot = self.env, self.env.robot
        pos, quat = self.desired()
        restart = (env.episode_length == 0).numpy()
        state = {k: getattr(robot, k).double().numpy() for k in
                 ("base_pos_w", "base_quat_w", "base_lin_vel_w", "base_ang_vel_b", "joint_pos", "joint_vel")}
        targets = robot.joint_pos.double().numpy().copy()
        if self.legs is not None:
            targets = env.action.targets(self.legs(obs), robot.joint_pos).double().numpy()
        for i, ctrl in enumerate(self.controllers):
            q = self.kin.configuration(state["base_pos_w"][i], state["base_quat_w"][i], state["joint_pos"][i])
            v = self.kin.velocity(state["base_quat_w"][i], state["base_lin_vel_w"][i], state["base_ang_vel_b"][i],
                                  state["joint_vel"][i])
            if restart[i]:
                ctrl.reset(q)
                self._previous[i] = None
            lin, ang = waypoint_twist(pos[i], quat[i], self._previous[i], env.step_dt)  # the waypoints' velocity
            self._previous[i] = (pos[i], quat[i])
            targets[i, ctrl.joints] = ctrl.step(q, v, pos[i], quat_to_rotation(quat[i]), lin, ang)
        targets = torch.as_tensor(targets, dtype=robot.joint_pos.dtype)
        return env.action.actions_for(targets, robot.joint_pos)
