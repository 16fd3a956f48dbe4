"""Edits of a robot's ``mujoco.MjSpec`` shared by the training scene (``envs.scene``) and the deployment
simulation (``deploy.sim_loop``), so that both simulate the robot the policy was trained on."""

from __future__ import annotations

import mujoco

from .anymal_d_arm import RobotDescription


def fix_base(spec: mujoco.MjSpec, robot: RobotDescription, height: float) -> None:
    """Weld the torso in the air: delete its free joint and place it ``height`` [m] above the origin."""
    base = spec.body(robot.base_body)
    spec.delete(base.first_joint())
    base.pos = [0.0, 0.0, height]


def compensate_arm_gravity(spec: mujoco.MjSpec, robot: RobotDescription, fraction: float) -> None:
    """Cancel ``fraction`` of the weight of every arm body (MuJoCo body gravcomp, applied by the drives)."""
    stack = [spec.body(robot.arm_base_body)]
    while stack:
        body = stack.pop()
        body.gravcomp = fraction
        stack.extend(body.bodies)
