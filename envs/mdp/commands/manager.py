"""The command manager (docs/design.md, "Commands"): base velocity, EE trajectory/twist, gait, then any
further command terms of the config (``commands.terms``). The policy observes them through the observation terms
``base_velocity_command`` (v_b, 3), ``ee_twist_command`` (v_EE, w_EE, 6), ``ee_goal_pose_command`` (goal
position 3, quaternion w x y z 4), ``ee_waypoint_pose_command`` (the next step's waypoint, 7: the pose-command
variant's input in place of the twist), ``swing_height_command`` (one per foot) and ``command`` (a further term's).

A further command term is a small class (``CommandTerm``): built as ``Class(num_envs, dt, gen, device,
**params)``, it holds ``command`` (N, d), and ``reset(ids, robot)`` / ``step(advance, robot)`` draw and
advance it (``advance`` (N,): the envs whose time moves this step).

The base velocity is always in the base frame B. The EE twist and the goal and waypoint poses are computed in
the task frame T and expressed in the command frame F of each env: the control frame C or the base frame B
(chosen per env by the curriculum manager, passed as ``use_control_frame``). T and C share the torso yaw, so vectors are
the same in both; B differs from C by the torso roll and pitch q_rp (q_base = q_yaw q_rp):
    x_C = x_T,   x_B = R(q_rp)^T x_C,   a position in C = p_T - (0, 0, z_torso - z_T),
    an orientation in C = q_T,  in B = q_rp^-1 q_T.
"""

from __future__ import annotations

import importlib
import inspect
from typing import Protocol

import torch

from cfg.loader import closest
from deploy.observations import EeObserved

from ... import lie
from ...env_cfg import CommandsCfg, CommandTermCfg
from ...scene import RobotData
from .base_velocity import BaseVelocityCommand
from .ee_trajectory import EeTrajectoryCommand
from .gait import GaitCommand


class CommandTerm(Protocol):
    command: torch.Tensor  # (N, d) what the policy observes

    def reset(self, ids: torch.Tensor, robot: RobotData) -> None: ...

    def step(self, advance: torch.Tensor, robot: RobotData) -> None: ...


def command_class(name: str, where: str) -> type:
    """The class of a command term: ``"package.module:Class"`` or a name in ``envs.mdp.commands``."""
    if ":" in name:
        module, attr = name.split(":", 1)
        try:
            found = getattr(importlib.import_module(module), attr, None)
        except ImportError as err:
            raise ValueError(f"{where}: cannot import '{module}' ({err})") from None
    else:
        from .. import commands

        found = getattr(commands, name, None)
        if found is None:
            classes = [n for n, c in vars(commands).items() if inspect.isclass(c)]
            raise ValueError(f"{where}: no command class '{name}' in envs.mdp.commands; closest: "
                             f"{closest(name, classes)} (or give 'package.module:Class')")
    if not inspect.isclass(found):
        raise ValueError(f"{where}: '{name}' is not a class")
    return found


def build_command_term(cfg: CommandTermCfg, num_envs: int, dt: float, gen: torch.Generator,
                       device: torch.device, where: str) -> CommandTerm:
    cls = command_class(cfg.cls, where)
    accepted = [p for p in inspect.signature(cls).parameters if p not in ("num_envs", "dt", "gen", "device")]
    unknown = [k for k in cfg.params if k not in accepted]
    if unknown:
        raise ValueError(f"{where}: {cls.__name__} has no parameters {unknown}; valid: {accepted}")
    return cls(num_envs, dt, gen, device, **cfg.params)


class CommandManager:
    def __init__(self, cfg: CommandsCfg, feet: tuple[str, ...], num_envs: int, shoulder_t: torch.Tensor,
                 task_frame_height: float, dt: float, gen: torch.Generator):
        device = shoulder_t.device
        self.cfg = cfg
        self.ee = EeTrajectoryCommand(cfg.ee, num_envs, shoulder_t, -task_frame_height, dt, gen)
        self.base_velocity = BaseVelocityCommand(cfg.base_velocity, num_envs, dt, gen, device)
        self.gait = GaitCommand(cfg.gait, feet, num_envs, dt, gen, device)
        self.stand_when_zero = cfg.gait.stand_when_zero_command
        z, unit = torch.zeros(num_envs, 3, device=device), torch.tensor([1.0, 0, 0, 0], device=device)
        self.ee_observed = EeObserved(z, z.clone(), z.clone(), unit.repeat(num_envs, 1), z.clone(), unit.repeat(num_envs, 1))
        self.terms: dict[str, CommandTerm] = {
            name: build_command_term(t, num_envs, dt, gen, device, f"commands.terms.{name}")
            for name, t in cfg.terms.items()}

    def apply(self, changes) -> None:
        """The configured ee / base_velocity settings with ``changes`` (``CommandChangeCfg``s, in order: later
        ones win) merged over them; a change naming an unknown setting or a bad value is a ConfigError."""
        from cfg.loader import from_dict, to_dict

        for name in ("ee", "base_velocity"):
            configured = getattr(self.cfg, name)
            merged = to_dict(configured)
            for change in changes:
                if change.command == name:
                    merged.update(change.params)
            getattr(self, name).set_cfg(from_dict(type(configured), merged, f"env.curriculum.command_changes ({name})"))

    def reset(self, ids: torch.Tensor, robot: RobotData) -> None:
        self.ee.reset(ids, robot.ee_pos_t, robot.ee_quat_t)
        self.base_velocity.reset(ids)
        self.gait.reset(ids)
        for term in self.terms.values():
            term.reset(ids, robot)

    def step(self, robot: RobotData, advance: torch.Tensor, use_control_frame: torch.Tensor) -> None:
        """Stage 8: advance the envs in ``advance`` by one control step; recompute every command, and the EE
        command as observed in each env's command frame (``ee_observed``, ``ee_command_in_frame``)."""
        self.base_velocity.step(advance)
        standing = self.base_velocity.is_zero if self.stand_when_zero else torch.zeros_like(advance)
        self.gait.step(advance, standing)
        self.ee.step(advance, robot.ee_pos_t, robot.ee_quat_t, robot)
        for term in self.terms.values():
            term.step(advance, robot)
        self.ee_observed = self.ee_command_in_frame(robot, use_control_frame)

    def ee_command_in_frame(self, robot: RobotData, use_control_frame: torch.Tensor) -> EeObserved:
        """The observed EE twist, the goal and the waypoint pose in each env's command frame
        (``use_control_frame`` (N,): C, else B)."""
        ee, q_rp = self.ee, robot.roll_pitch_quat
        to_b = ~use_control_frame.unsqueeze(-1)
        torso_above_t = robot.base_pos_w[:, 2] - robot.task_origin_w[:, 2]

        def vector(x_t: torch.Tensor) -> torch.Tensor:  # x_C = x_T, x_B = R(q_rp)^T x_C
            return torch.where(to_b, lie.quat_apply_inv(q_rp, x_t), x_t)

        def pose(pos_t: torch.Tensor, quat_t: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
            pos_c = pos_t.clone()
            pos_c[:, 2] -= torso_above_t  # C is at the torso, T at the task-frame origin below it
            quat = torch.where(to_b, lie.quat_mul(lie.quat_conj(q_rp), quat_t), quat_t)
            return vector(pos_c), lie.quat_canonical(quat)

        lin_t, ang_t = ee.observed_twist
        return EeObserved(vector(lin_t), vector(ang_t), *pose(ee.goal_pos, ee.goal_quat),
                          *pose(ee.waypoint_pos, ee.waypoint_quat))
