"""The observation terms of ``envs.mdp.observations`` computed with numpy from one MuJoCo state, as a robot's
computer would: ``TERMS[name](controller, data, **params) -> (d,)``. The deployment card lists the terms of
each observation group (the training config's ``env.observations.groups``); ``deploy.controller.Controller``
concatenates them in that order. Terms the robot cannot measure (the privileged disturbances) are what the
deployment simulation knows: no disturbance is applied there, so they are zero.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

import mujoco
import numpy as np

from . import se3

if TYPE_CHECKING:
    from .controller import Controller

Term = Callable[..., np.ndarray]


class EeObserved(NamedTuple):
    """The EE command in the policy's command frame, as its terms read it (numpy (3,) / (4,) here, torch (N, 3) /
    (N, 4) in ``envs.mdp.commands.manager``): the observed (saturated) twist, the goal and the next control
    step's waypoint (quaternions w x y z, w >= 0)."""

    lin: Any
    ang: Any
    goal_pos: Any
    goal_quat: Any
    waypoint_pos: Any
    waypoint_quat: Any


def _joints(c: "Controller", joints) -> list[int]:
    return c.robot.joint_indices(joints)


# ------------------------------------------------------------------------------------------ policy terms
def joint_pos_history(c: "Controller", data: mujoco.MjData, joints=None) -> np.ndarray:
    j = _joints(c, joints)
    return (c.history[:, j] - c.default[j]).reshape(-1)


def projected_gravity(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return se3.quat_apply_inv(c.base(data)[1], np.array([0.0, 0.0, -1.0]))


def base_lin_vel(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    _, quat, lin_w, _ = c.base(data)
    return se3.quat_apply_inv(quat, lin_w)


def base_ang_vel(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return np.asarray(c.base(data)[3])


def joint_pos(c: "Controller", data: mujoco.MjData, joints=None) -> np.ndarray:
    j = _joints(c, joints)
    return data.qpos[c.qadr[j]] - c.default[j]


def joint_vel(c: "Controller", data: mujoco.MjData, joints=None) -> np.ndarray:
    return data.qvel[c.dadr[_joints(c, joints)]]


def actions(c: "Controller", data: mujoco.MjData, joints=None) -> np.ndarray:
    return c.last_action[_joints(c, joints)]


def base_velocity_command(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return c.base_command


def ee_twist_command(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    ee = c.ee_observed
    return np.concatenate((ee.lin, ee.ang))


def ee_goal_pose_command(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    ee = c.ee_observed
    return np.concatenate((ee.goal_pos, ee.goal_quat))


def ee_waypoint_pose_command(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    ee = c.ee_observed
    return np.concatenate((ee.waypoint_pos, ee.waypoint_quat))


def swing_height_command(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return c.swing_heights()


def command(c: "Controller", data: mujoco.MjData, term: str) -> np.ndarray:
    """A further command term's command: the deployment sets it (``controller.extra_commands[term]``)."""
    if term not in c.extra_commands:
        raise ValueError(f"the policy observes the command term '{term}': set controller.extra_commands['{term}']")
    return np.asarray(c.extra_commands[term], dtype=np.float64)


# -------------------------------------------------------------------------------------- privileged terms
def feet_contact(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return c.in_contact.astype(np.float64)


def feet_friction(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return c.model.geom_friction[c.foot_geoms, 0]


def feet_air_time(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return c.air_time


def base_wrench(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return np.zeros(6)


def base_push(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return np.zeros(6)


def base_mass(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return np.zeros(1)  # the torso mass change of the randomization: none here


def ee_wrench(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return np.zeros(6)


def ee_mass(c: "Controller", data: mujoco.MjData) -> np.ndarray:
    return np.array([c.model.body_mass[c.payload]])


TERMS: dict[str, Term] = {f.__name__: f for f in (
    joint_pos_history, projected_gravity, base_lin_vel, base_ang_vel, joint_pos, joint_vel, actions,
    base_velocity_command, ee_twist_command, ee_goal_pose_command, ee_waypoint_pose_command, swing_height_command,
    command,
    feet_contact, feet_friction, feet_air_time, base_wrench, base_push, base_mass, ee_wrench, ee_mass)}
