"""Actions (SPEC 4.2): joint position offsets from the CURRENT joint positions.

    a = [a_arm (6), a_legs (12)]                         (actuator order, robots.anymal_d_arm)
    q_target = clip(q_t + s * clamp(a / sigma_a, -1, 1), q_min, q_max)

with per-joint scale s (``arm_scale`` for the arm, ``leg_scale`` for the legs). The simulator's PD servos
track q_target for the 8 substeps of the control step.
"""

from __future__ import annotations

import torch

from ..env_cfg import ActionsCfg


class JointOffsetAction:
    """Maps policy actions to joint position targets."""

    def __init__(self, cfg: ActionsCfg, num_arm: int, num_joints: int, lower: torch.Tensor, upper: torch.Tensor):
        self.sigma = cfg.sigma
        scale = torch.full((num_joints,), cfg.leg_scale, device=lower.device)
        scale[:num_arm] = cfg.arm_scale
        self.scale, self.lower, self.upper = scale, lower, upper

    def targets(self, actions: torch.Tensor, joint_pos: torch.Tensor) -> torch.Tensor:
        """Joint position targets (N, 18) for ``actions`` (N, 18) at the current ``joint_pos``."""
        offset = self.scale * torch.clamp(actions / self.sigma, -1.0, 1.0)
        return torch.clamp(joint_pos + offset, self.lower, self.upper)
