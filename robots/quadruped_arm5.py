"""Constants of a small quadruped with a 5-DoF arm (`quadruped_arm5.xml`): the second robot, which shows that
a new robot is one MJCF file, one module like this one and a task YAML (``cfg/quadruped_arm5_stand.yaml``).

Not a model of a real robot: every number differs from anymal_d_arm on purpose, so that code
assuming 18 joints, a 6-DoF arm or ANYmal's heights fails its tests. Orders: actions / actuators /
``qpos[7:]``: arm (5) then legs LF, LH, RF, RH x (HAA, HFE, KFE); feet LF, LH, RF, RH.
"""

from __future__ import annotations

import os

from .description import RobotDescription

XML_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "quadruped_arm5.xml")

FEET = ("LF", "LH", "RF", "RH")
ARM_JOINTS = ("shoulder_yaw", "shoulder_pitch", "elbow_pitch", "wrist_pitch", "wrist_roll")
LEG_JOINTS = tuple(f"{leg}_{j}" for leg in FEET for j in ("HAA", "HFE", "KFE"))
JOINT_NAMES = ARM_JOINTS + LEG_JOINTS

# default pose [rad]: the arm bent forward, EE in front of and above the shoulder (checked by
# tests/robots/test_quadruped_arm5.py), legs as ANYmal's stance
DEFAULT_ARM_POS = (0.0, -0.3, 1.8, 0.3, 0.0)
_LEG_DEFAULT = {"LF": (0.0, 0.4, -0.8), "LH": (0.0, -0.4, 0.8), "RF": (0.0, 0.4, -0.8), "RH": (0.0, -0.4, 0.8)}
DEFAULT_JOINT_POS = DEFAULT_ARM_POS + tuple(v for leg in FEET for v in _LEG_DEFAULT[leg])

_HAA = {"LF": (-0.6, 0.5), "LH": (-0.6, 0.5), "RF": (-0.5, 0.6), "RH": (-0.5, 0.6)}
ARM_LIMITS = ((-3.0, 3.0), (-1.6, 1.6), (0.0, 2.8), (-1.8, 1.8), (-3.0, 3.0))
JOINT_LIMITS = ARM_LIMITS + tuple(lim for leg in FEET for lim in (_HAA[leg], (-6.28, 6.28), (-6.28, 6.28)))

TORQUE_LIMITS = (30.0, 30.0, 30.0, 15.0, 15.0) + (40.0,) * 12  # [N m]
VELOCITY_LIMITS = (10.0,) * 17  # [rad/s] recorded only
KP = (50.0, 50.0, 50.0, 30.0, 30.0) + (40.0,) * 12  # [N m / rad]
KD = (2.5, 2.5, 2.5, 1.5, 1.5) + (1.0,) * 12  # [N m s / rad]

TORSO_MASS = 12.0
LEG_LINK_MASSES = {"HIP": 0.25, "THIGH": 2.0, "SHANK": 0.4}
ARM_LINK_MASSES = {"arm_base": 0.8, "shoulder_link": 1.2, "upper_arm": 0.9, "forearm": 0.6, "wrist": 0.4,
                   "flange": 0.05}
TOTAL_MASS = TORSO_MASS + 4 * sum(LEG_LINK_MASSES.values()) + sum(ARM_LINK_MASSES.values())

ROBOT_CONTACT_BODIES = ("trunk",) + tuple(f"{leg}_THIGH" for leg in FEET) + tuple(f"{leg}_SHANK" for leg in FEET)
ARM_CONTACT_BODIES = ("upper_arm", "forearm", "wrist")

# [m] settled torso height under PD at the default pose (tests/robots/test_quadruped_arm5.py) and the height
# at which the feet of the rigid default pose touch flat ground
NOMINAL_BASE_HEIGHT = 0.392
SPAWN_BASE_HEIGHT = 0.412

QUADRUPED_ARM5 = RobotDescription(
    name="quadruped_arm5",
    xml_path=XML_PATH,
    joint_names=JOINT_NAMES,
    arm_joints=ARM_JOINTS,
    leg_joints=LEG_JOINTS,
    default_joint_pos=DEFAULT_JOINT_POS,
    joint_limits=JOINT_LIMITS,
    torque_limits=TORQUE_LIMITS,
    velocity_limits=VELOCITY_LIMITS,
    kp=KP,
    kd=KD,
    feet=FEET,
    base_body="trunk",
    arm_base_body="arm_base",
    ee_site="ee",
    shoulder_site="shoulder",
    imu_site="imu",
    foot_sites=tuple(f"{leg}_FOOT" for leg in FEET),
    foot_geoms=tuple(f"{leg}_FOOT" for leg in FEET),
    ee_payload_body="ee_payload",
    robot_contact_bodies=ROBOT_CONTACT_BODIES,
    arm_contact_bodies=ARM_CONTACT_BODIES,
    foot_contact_sensors=tuple(f"{leg}_FOOT_contact" for leg in FEET),
    robot_contact_sensors=tuple(f"{b}_contact" for b in ROBOT_CONTACT_BODIES),
    arm_contact_sensors=tuple(f"{b}_contact" for b in ARM_CONTACT_BODIES),
    foot_vel_sensors=tuple(f"{leg}_FOOT_linvel" for leg in FEET),
    ee_linvel_sensor="ee_linvel",
    ee_angvel_sensor="ee_angvel",
    nominal_base_height=NOMINAL_BASE_HEIGHT,
    spawn_base_height=SPAWN_BASE_HEIGHT,
    total_mass=TOTAL_MASS,
)
