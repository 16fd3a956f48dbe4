"""Commands (SPEC 4.4): EE trajectories and twist, base velocity, gait; composed by the command manager."""

from .base_velocity import BaseVelocityCommand
from .ee_trajectory import EeTrajectoryCommand
from .gait import GAITS, Gait, GaitCommand
from .manager import COMMAND_DIM, CommandManager

__all__ = ["COMMAND_DIM", "GAITS", "BaseVelocityCommand", "CommandManager", "EeTrajectoryCommand", "Gait",
           "GaitCommand"]
