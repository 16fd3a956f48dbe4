"""Robot models (MJCF) and their constants.

    >>> import robots
    >>> robots.ANYMAL_D_ARM.xml_path          # the MJCF file, loadable by MuJoCo and Pinocchio
    >>> robots.ANYMAL_D_ARM.joint_names       # actuator (= action) order
"""

from .anymal_d_arm import ANYMAL_D_ARM
from .description import RobotDescription, select
from .quadruped_arm5 import QUADRUPED_ARM5

ROBOTS = {r.name: r for r in (ANYMAL_D_ARM, QUADRUPED_ARM5)}

__all__ = ["ANYMAL_D_ARM", "QUADRUPED_ARM5", "ROBOTS", "RobotDescription", "select"]
