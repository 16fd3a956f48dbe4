"""Robot models (MJCF) and their constants.

    >>> import robots
    >>> robots.ANYMAL_D_ARM.xml_path          # the MJCF file, loadable by MuJoCo and Pinocchio
    >>> robots.ANYMAL_D_ARM.joint_names       # actuator (= action) order
"""

from .anymal_d_arm import ANYMAL_D_ARM, RobotDescription

ROBOTS = {ANYMAL_D_ARM.name: ANYMAL_D_ARM}

__all__ = ["ANYMAL_D_ARM", "ROBOTS", "RobotDescription"]
