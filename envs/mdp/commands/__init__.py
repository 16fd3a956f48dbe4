"""Commands: EE trajectories and twist, base velocity, gait; composed by the command manager
(docs/design.md, "Commands")."""

from .base_velocity import BaseVelocityCommand
from .ee_trajectory import EeTrajectoryCommand
from .gait import GaitCommand, foot_offsets
from .manager import CommandManager

__all__ = ["BaseVelocityCommand", "CommandManager", "EeTrajectoryCommand", "GaitCommand", "foot_offsets"]
