"""Terminations and time-outs (docs/design.md, "Terminations").

terminated = torso-ground contact | |roll| or |pitch| > max_roll_pitch | torso height < h_min
             (h_min: the curriculum manager's, cfg.min_base_height unless a ramp is configured)
time_out   = episode length >= max episode length   (a truncation: every critic bootstraps it)
A diverged simulation is neither: the env resets it and counts it, and its step carries no reward.
"""

from __future__ import annotations

import torch

from .. import lie
from ..env_cfg import TerminationsCfg
from ..scene import RobotData


def terminated(cfg: TerminationsCfg, robot: RobotData, floating_base: bool, min_base_height: float) -> torch.Tensor:
    """(N,) bool: the robot fell; ``min_base_height`` [m] is the current torso-height limit (h_min)."""
    if not floating_base:
        return torch.zeros(robot.base_pos_w.shape[0], dtype=torch.bool, device=robot.base_pos_w.device)
    tilted = (lie.roll_pitch(robot.base_quat_w).abs() > cfg.max_roll_pitch).any(dim=-1)
    low = robot.base_height < min_base_height
    done = tilted | low
    if cfg.torso_contact:
        done |= robot.torso_contact_force > cfg.contact_force
    return done


def time_out(episode_length: torch.Tensor, max_episode_length: int) -> torch.Tensor:
    return episode_length >= max_episode_length
