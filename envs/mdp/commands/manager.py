"""The command manager: base velocity, EE trajectory/twist, gait; the 20-d command vector (SPEC 4.4).

    c = [v_b (3) | v_EE, w_EE (6) | goal position (3), goal quaternion w x y z (4) | swing heights (4)]

The base velocity is always in the base frame B. The EE twist and goal pose are computed in the task
frame T and expressed in the command frame F of each env: the control frame C or the base frame B
(chosen by the curriculum manager, ``use_control_frame``). T and C share the torso yaw, so vectors are
the same in both; B differs from C by the torso roll and pitch q_rp (q_base = q_yaw q_rp):
    x_C = x_T,   x_B = R(q_rp)^T x_C,   goal position in C = p_T - (0, 0, z_torso - z_T),
    goal orientation in C = q_T,  in B = q_rp^-1 q_T.
"""

from __future__ import annotations

import torch

from ... import lie
from ...env_cfg import CommandsCfg
from ...scene import RobotData
from .base_velocity import BaseVelocityCommand
from .ee_trajectory import EeTrajectoryCommand
from .gait import GaitCommand

COMMAND_DIM = 20


class CommandManager:
    def __init__(self, cfg: CommandsCfg, num_envs: int, shoulder_t: torch.Tensor, task_frame_height: float,
                 dt: float, gen: torch.Generator):
        device = shoulder_t.device
        self.ee = EeTrajectoryCommand(cfg.ee, num_envs, shoulder_t, -task_frame_height, dt, gen)
        self.base_velocity = BaseVelocityCommand(cfg.base_velocity, num_envs, dt, gen, device)
        self.gait = GaitCommand(cfg.gait, num_envs, dt, gen, device)
        self.stand_when_zero = cfg.gait.stand_when_zero_command
        self.use_control_frame = torch.zeros(num_envs, dtype=torch.bool, device=device)

    def reset(self, ids: torch.Tensor, robot: RobotData) -> None:
        self.ee.reset(ids, robot.ee_pos_t, robot.ee_quat_t)
        self.base_velocity.reset(ids)
        self.gait.reset(ids)

    def step(self, robot: RobotData, advance: torch.Tensor) -> None:
        """Stage 8: advance the envs in ``advance`` by one control step; recompute every command."""
        self.base_velocity.step(advance)
        standing = self.base_velocity.is_zero if self.stand_when_zero else torch.zeros_like(advance)
        self.gait.step(advance, standing)
        self.ee.step(advance, robot.ee_pos_t, robot.ee_quat_t, robot)

    def ee_command_in_frame(self, robot: RobotData) -> tuple[torch.Tensor, ...]:
        """Observed EE linear and angular velocity, goal position and orientation in each env's command frame."""
        ee, q_rp = self.ee, robot.roll_pitch_quat
        lin_t, ang_t = ee.observed_twist
        goal_pos_c = ee.goal_pos.clone()
        goal_pos_c[:, 2] -= robot.base_pos_w[:, 2] - robot.task_origin_w[:, 2]
        to_b = ~self.use_control_frame.unsqueeze(-1)
        lin = torch.where(to_b, lie.quat_apply_inv(q_rp, lin_t), lin_t)
        ang = torch.where(to_b, lie.quat_apply_inv(q_rp, ang_t), ang_t)
        pos = torch.where(to_b, lie.quat_apply_inv(q_rp, goal_pos_c), goal_pos_c)
        quat = torch.where(to_b, lie.quat_mul(lie.quat_conj(q_rp), ee.goal_quat), ee.goal_quat)
        return lin, ang, pos, lie.quat_canonical(quat)

    def vector(self, robot: RobotData) -> torch.Tensor:
        """The command c_t (N, 20) observed by the policy."""
        lin, ang, pos, quat = self.ee_command_in_frame(robot)
        return torch.cat((self.base_velocity.command, lin, ang, pos, quat, self.gait.swing_height), dim=-1)
