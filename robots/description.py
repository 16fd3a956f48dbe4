"""The description of one robot model: what a backend, an MDP term or the deploy loop needs to know about it.

Every robot is one module of constants in this folder (e.g. ``anymal_d_arm.py``) that builds one
``RobotDescription``, registered in ``robots.ROBOTS``. Conventions every description follows: actuated joints
in actuator (= action) order; ``arm_joints`` and ``leg_joints`` partition them; feet, foot sites, foot geoms
and foot sensors in the same foot order. Code outside ``robots/`` selects joints by name
(``joint_indices``), never by index.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass


def select(names: Sequence[str], patterns: str | Sequence[str], what: str) -> list[int]:
    """Indices into ``names`` of the entries that fully match one of the regular expressions ``patterns``, in
    the order of ``names``; a pattern that matches nothing is an error naming the closest valid names."""
    patterns = [patterns] if isinstance(patterns, str) else list(patterns)
    for p in patterns:
        if not any(re.fullmatch(p, n) for n in names):
            hint = difflib.get_close_matches(p, list(names), n=3, cutoff=0.4)
            raise ValueError(f"no {what} matches '{p}'; closest: {hint} (valid: {', '.join(names)})")
    return [i for i, n in enumerate(names) if any(re.fullmatch(p, n) for p in patterns)]


@dataclass(frozen=True)
class RobotDescription:
    """Everything a backend or an MDP term needs to know about one robot model."""

    name: str
    xml_path: str
    joint_names: tuple[str, ...]
    arm_joints: tuple[str, ...]
    leg_joints: tuple[str, ...]
    default_joint_pos: tuple[float, ...]
    joint_limits: tuple[tuple[float, float], ...]
    torque_limits: tuple[float, ...]
    velocity_limits: tuple[float, ...]
    kp: tuple[float, ...]
    kd: tuple[float, ...]
    feet: tuple[str, ...]
    base_body: str
    arm_base_body: str
    ee_site: str
    shoulder_site: str
    imu_site: str
    foot_sites: tuple[str, ...]
    foot_geoms: tuple[str, ...]
    ee_payload_body: str
    robot_contact_bodies: tuple[str, ...]
    arm_contact_bodies: tuple[str, ...]
    foot_contact_sensors: tuple[str, ...]
    robot_contact_sensors: tuple[str, ...]
    arm_contact_sensors: tuple[str, ...]
    foot_vel_sensors: tuple[str, ...]
    ee_linvel_sensor: str
    ee_angvel_sensor: str
    nominal_base_height: float
    spawn_base_height: float
    total_mass: float

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    @property
    def num_arm_joints(self) -> int:
        return len(self.arm_joints)

    def default_pose(self, arm: tuple[float, ...] | list[float] | None = None) -> tuple[float, ...]:
        """The default joint positions, actuator order, with the arm's replaced by ``arm`` if given
        (checked: one value per arm joint, within its limits)."""
        if arm is None:
            return self.default_joint_pos
        n, ids = self.num_arm_joints, [self.joint_names.index(j) for j in self.arm_joints]
        if len(arm) != n:
            joints = ", ".join(self.arm_joints)
            raise ValueError(f"default_arm_pos needs {n} values (joints {joints}), got {len(arm)}")
        pose = list(self.default_joint_pos)
        for i, q in zip(ids, arm):
            lo, hi = self.joint_limits[i]
            if not lo <= q <= hi:
                raise ValueError(f"default_arm_pos: {self.joint_names[i]} = {q} rad is outside its limits [{lo}, {hi}]")
            pose[i] = float(q)
        return tuple(pose)

    def joint_values(self, by_selection: Mapping[str, float], default: float) -> list[float]:
        """One value per joint (actuator order) from ``{selection: value}`` (a selection as ``joint_indices``
        takes it: "arm", "legs" or a joint-name regular expression); unnamed joints get ``default``, a joint
        named by two selections is an error."""
        values: list[float | None] = [None] * self.num_joints
        for sel, value in by_selection.items():
            for i in self.joint_indices(sel):
                if values[i] is not None:
                    raise ValueError(f"joint {self.joint_names[i]} is named by two selections (one is '{sel}')")
                values[i] = float(value)
        return [default if v is None else v for v in values]

    def joint_indices(self, joints: str | Sequence[str] | None) -> list[int]:
        """Actuator-order indices of a joint selection: None (every joint), ``"arm"`` / ``"legs"`` (the
        description's groups) or joint-name regular expressions, e.g. ``[".*_HAA"]``."""
        groups = {"arm": self.arm_joints, "legs": self.leg_joints}
        if joints is None:
            return list(range(self.num_joints))
        if isinstance(joints, str) and joints in groups:
            return select(self.joint_names, [re.escape(n) for n in groups[joints]], "joint")
        return select(self.joint_names, joints, "joint")
