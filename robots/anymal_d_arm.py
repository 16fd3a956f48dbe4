"""Constants of the ANYmal-D-like quadruped with a DynaArm-like arm (`anymal_d_arm.xml`).

Everything that names or parametrises the robot lives here, once: joint names in actuator (= action)
order, the default pose, PD gains, limits, masses, and the names of the sites, bodies, geoms and sensors
the physics backend and the MDP read. `tests/robots/test_model.py` checks the MJCF against these numbers.

Order conventions (used everywhere in this repository):
  * actions / actuators / ``qpos[7:]`` / ``qvel[6:]``: arm (6) then legs LF, LH, RF, RH x (HAA, HFE, KFE);
  * feet: LF, LH, RF, RH.
"""

from __future__ import annotations

import os

from .description import RobotDescription

XML_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "anymal_d_arm.xml")

FEET = ("LF", "LH", "RF", "RH")
ARM_JOINTS = (
    "shoulder_rotation",
    "shoulder_flexion",
    "elbow_flexion",
    "forearm_rotation",
    "wrist_flexion",
    "wrist_rotation",
)
LEG_JOINTS = tuple(f"{leg}_{j}" for leg in FEET for j in ("HAA", "HFE", "KFE"))
JOINT_NAMES = ARM_JOINTS + LEG_JOINTS  # actuator order = action order

# Default pose [rad]: the arm's "ready" pose (EE in front of and above the shoulder) and the ANYmal
# stance (HFE +0.4 front / -0.4 hind, KFE -0.8 front / +0.8 hind).
DEFAULT_ARM_POS = (0.0, -0.7, 1.4, 0.0, 0.0, 0.0)
_LEG_DEFAULT = {"LF": (0.0, 0.4, -0.8), "LH": (0.0, -0.4, 0.8), "RF": (0.0, 0.4, -0.8), "RH": (0.0, -0.4, 0.8)}
DEFAULT_LEG_POS = tuple(v for leg in FEET for v in _LEG_DEFAULT[leg])
DEFAULT_JOINT_POS = DEFAULT_ARM_POS + DEFAULT_LEG_POS

# Joint limits [rad] in actuator order.
_HAA_LIMITS = {"LF": (-0.785, 0.611), "LH": (-0.785, 0.611), "RF": (-0.611, 0.785), "RH": (-0.611, 0.785)}
ARM_LIMITS = ((-4.31, 4.31), (-1.72, 1.72), (0.0, 3.09), (-4.71, 4.71), (-1.82, 1.82), (-1.57, 4.71))
LEG_LIMITS = tuple(lim for leg in FEET for lim in (_HAA_LIMITS[leg], (-9.42, 9.42), (-9.42, 9.42)))
JOINT_LIMITS = ARM_LIMITS + LEG_LIMITS

# Actuators: position servos in the simulator at 400 Hz.
TORQUE_LIMITS = (80.0, 80.0, 80.0, 60.0, 60.0, 60.0) + (80.0,) * 12  # [N m]
VELOCITY_LIMITS = (8.5,) * 18  # [rad/s] ANYdrive figure, recorded (MuJoCo position servos have none)
KP = (100.0,) * 6 + (80.0,) * 12  # [N m / rad]
KD = (5.0,) * 6 + (2.0,) * 12  # [N m s / rad]
ARMATURE = (0.02,) * 6 + (0.0,) * 12  # [kg m^2]; the light wrist is unstable at 400 Hz without it

# Masses [kg].
TORSO_MASS = 26.36
LEG_LINK_MASSES = {"HIP": 0.366, "THIGH": 5.132, "SHANK": 0.796}
ARM_LINK_MASSES = {
    "arm_base": 1.94,
    "shoulder": 2.825,
    "upper_arm": 2.120,
    "elbow": 0.823,
    "forearm": 1.237,
    "wrist": 1.150,
    "flange": 0.048,
}
TOTAL_MASS = TORSO_MASS + 4 * sum(LEG_LINK_MASSES.values()) + sum(ARM_LINK_MASSES.values())

# Frames and bodies.
BASE_BODY = "base"
ARM_BASE_BODY = "arm_base"
EE_SITE = "ee"
SHOULDER_SITE = "shoulder"  # centre of the EE goal-sampling sphere (base frame (0.1425, 0, 0.3015))
IMU_SITE = "imu"
FOOT_SITES = tuple(f"{leg}_FOOT" for leg in FEET)
FOOT_GEOMS = tuple(f"{leg}_FOOT" for leg in FEET)
EE_PAYLOAD_BODY = "ee_payload"  # massless at nominal; EE mass randomization writes its mass
ROBOT_CONTACT_BODIES = ("base",) + tuple(f"{leg}_THIGH" for leg in FEET) + tuple(f"{leg}_SHANK" for leg in FEET)
ARM_CONTACT_BODIES = ("upper_arm", "elbow", "forearm", "wrist")

# Sensors (names in the MJCF). Contact sensors report (found, fx, fy, fz) with the force that geom1/body1
# exerts on the other side, in the world frame (netforce reduction): the force ON the robot is minus it.
FOOT_CONTACT_SENSORS = tuple(f"{leg}_FOOT_contact" for leg in FEET)
ROBOT_CONTACT_SENSORS = tuple(f"{b}_contact" for b in ROBOT_CONTACT_BODIES)
ARM_CONTACT_SENSORS = tuple(f"{b}_contact" for b in ARM_CONTACT_BODIES)
FOOT_VEL_SENSORS = tuple(f"{leg}_FOOT_linvel" for leg in FEET)
EE_LINVEL_SENSOR = "ee_linvel"
EE_ANGVEL_SENSOR = "ee_angvel"

# Base height [m] of the settled robot on flat ground under PD at the default pose (measured on this
# model by tests/robots/test_model.py::test_stands_under_pd; the legs sag ~5 cm from the rigid 0.59 m).
NOMINAL_BASE_HEIGHT = 0.538
# Base height [m] at which the feet of the rigid default pose touch flat ground (spawn height).
SPAWN_BASE_HEIGHT = 0.59


ANYMAL_D_ARM = RobotDescription(
    name="anymal_d_arm",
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
    base_body=BASE_BODY,
    arm_base_body=ARM_BASE_BODY,
    ee_site=EE_SITE,
    shoulder_site=SHOULDER_SITE,
    imu_site=IMU_SITE,
    foot_sites=FOOT_SITES,
    foot_geoms=FOOT_GEOMS,
    ee_payload_body=EE_PAYLOAD_BODY,
    robot_contact_bodies=ROBOT_CONTACT_BODIES,
    arm_contact_bodies=ARM_CONTACT_BODIES,
    foot_contact_sensors=FOOT_CONTACT_SENSORS,
    robot_contact_sensors=ROBOT_CONTACT_SENSORS,
    arm_contact_sensors=ARM_CONTACT_SENSORS,
    foot_vel_sensors=FOOT_VEL_SENSORS,
    ee_linvel_sensor=EE_LINVEL_SENSOR,
    ee_angvel_sensor=EE_ANGVEL_SENSOR,
    nominal_base_height=NOMINAL_BASE_HEIGHT,
    spawn_base_height=SPAWN_BASE_HEIGHT,
    total_mass=TOTAL_MASS,
)
