"""The scene of a task: the compiled MuJoCo model (robot + terrain) and the named state the MDP reads.

``Scene.read`` is stage 3 of the env step: it turns the backend's raw batched arrays (``PhysicsState``)
into named, frame-resolved robot quantities (``RobotData``), all as torch tensors on the env device.
Frames (docs/design.md, "Frames"): W world, B base (torso), C control (torso position, torso yaw only),
T task (torso x, y and yaw, at a fixed height above the ground).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import torch

from robots import RobotDescription
from robots.spec import apply_physics, robot_spec

from . import lie
from .env_cfg import EnvCfg
from .mdp.terrain import Terrain, add_to_spec
from .physics import PhysicsState, name_to_id

GRAVITY_W = (0.0, 0.0, -1.0)


@dataclass
class RobotData:
    """Robot state after a step (N envs). Suffix _w: world frame, _b: base frame, _t: task frame."""

    base_pos_w: torch.Tensor  # (N, 3)
    base_quat_w: torch.Tensor  # (N, 4) w x y z
    base_lin_vel_w: torch.Tensor  # (N, 3)
    base_lin_vel_b: torch.Tensor  # (N, 3)
    base_ang_vel_b: torch.Tensor  # (N, 3)
    projected_gravity_b: torch.Tensor  # (N, 3) unit gravity direction in B
    base_height: torch.Tensor  # (N,) torso height above the ground below it [m]
    yaw_quat_w: torch.Tensor  # (N, 4) orientation of C and T
    roll_pitch_quat: torch.Tensor  # (N, 4) q_rp with q_base = q_yaw * q_rp (B relative to C)
    task_origin_w: torch.Tensor  # (N, 3) origin of T
    joint_pos: torch.Tensor  # (N, J) actuator order (robot description's joint_names)
    joint_vel: torch.Tensor  # (N, J)
    joint_torque: torch.Tensor  # (N, J) applied actuator forces [N m]
    ee_pos_w: torch.Tensor  # (N, 3)
    ee_quat_w: torch.Tensor  # (N, 4)
    ee_lin_vel_w: torch.Tensor  # (N, 3)
    ee_ang_vel_w: torch.Tensor  # (N, 3)
    ee_pos_t: torch.Tensor  # (N, 3)
    ee_quat_t: torch.Tensor  # (N, 4)
    foot_pos_w: torch.Tensor  # (N, F, 3) feet in the description's order
    foot_vel_w: torch.Tensor  # (N, F, 3)
    foot_height: torch.Tensor  # (N, F) sole height above the ground below it [m]
    foot_force_w: torch.Tensor  # (N, F, 3) contact force on each foot [N]
    robot_contact_force: torch.Tensor  # (N, K) |contact force| of robot_contact_bodies with the ground [N]
    torso_contact_force: torch.Tensor  # (N,) |contact force| of the base body with the ground [N]
    arm_contact_force: torch.Tensor  # (N, L) |contact force| on each of arm_contact_bodies [N]

    def with_rows(self, ids: torch.Tensor, rows: "RobotData") -> "RobotData":
        """A copy with the rows ``ids`` replaced by ``rows`` (the state of those envs only, e.g. after a reset);
        the tensors of ``self`` are not modified."""
        return RobotData(**{k: v.index_copy(0, ids, getattr(rows, k)) for k, v in vars(self).items()})


def build_model(cfg: EnvCfg, robot: RobotDescription, terrain: Terrain) -> mujoco.MjModel:
    """Compile the task's model: the robot MJCF, optionally with a fixed base, on the terrain."""
    r = cfg.robot
    spec = robot_spec(robot, r.fixed_base, r.fixed_base_height, r.arm_gravity_compensation)
    add_to_spec(spec, terrain)
    model = spec.compile()
    apply_physics(model, cfg.sim.timestep, cfg.sim.solver, cfg.sim.iterations, cfg.sim.tolerance)
    return model


class Scene:
    """The compiled model and the index tables that slice the backend state into ``RobotData``."""

    def __init__(self, cfg: EnvCfg, robot: RobotDescription, terrain: Terrain, device: torch.device):
        self.cfg, self.robot, self.terrain, self.device = cfg, robot, terrain.to(device), device
        self.model = build_model(cfg, robot, terrain)
        m, obj = self.model, mujoco.mjtObj
        self.floating_base = not cfg.robot.fixed_base
        joints = [name_to_id(m, obj.mjOBJ_JOINT, j) for j in robot.joint_names]
        self.qpos_idx = torch.tensor([m.jnt_qposadr[j] for j in joints], device=device)
        self.qvel_idx = torch.tensor([m.jnt_dofadr[j] for j in joints], device=device)
        self.ee_site = name_to_id(m, obj.mjOBJ_SITE, robot.ee_site)
        self.foot_sites = torch.tensor([name_to_id(m, obj.mjOBJ_SITE, s) for s in robot.foot_sites], device=device)
        self.shoulder_b = torch.tensor(m.site_pos[name_to_id(m, obj.mjOBJ_SITE, robot.shoulder_site)],
                                       dtype=torch.float32, device=device)
        self.base_body = name_to_id(m, obj.mjOBJ_BODY, robot.base_body)
        self.ee_payload_body = name_to_id(m, obj.mjOBJ_BODY, robot.ee_payload_body)
        self.foot_geoms = torch.tensor([name_to_id(m, obj.mjOBJ_GEOM, g) for g in robot.foot_geoms], device=device)
        self._foot_contact = self._sensor_index(robot.foot_contact_sensors)
        self._robot_contact = self._sensor_index(robot.robot_contact_sensors)
        self._arm_contact = self._sensor_index(robot.arm_contact_sensors)
        self._torso_contact = robot.robot_contact_bodies.index(robot.base_body)
        self._foot_vel = self._sensor_index(robot.foot_vel_sensors)
        self._ee_vel = self._sensor_index((robot.ee_linvel_sensor, robot.ee_angvel_sensor))
        self.default_joint_pos = torch.tensor(robot.default_pose(cfg.robot.default_arm_pos), device=device)
        lo, hi = torch.tensor(robot.joint_limits, device=device).T
        self.joint_lower, self.joint_upper = lo, hi
        height = cfg.commands.ee.task_frame_height
        self.task_frame_height = robot.nominal_base_height if height is None else height
        self.fixed_base_pos = torch.tensor([0.0, 0.0, cfg.robot.fixed_base_height], device=device)
        self._joint_ids: dict[tuple, torch.Tensor] = {}

    def joint_ids(self, joints: str | Sequence[str] | None) -> torch.Tensor | slice:
        """Actuator-order indices of a joint selection by name (``RobotDescription.joint_indices``: None, "arm",
        "legs" or joint-name regular expressions), as a slice when they are contiguous, else a tensor; cached."""
        key = joints if joints is None or isinstance(joints, str) else tuple(joints)
        if key not in self._joint_ids:
            ids = self.robot.joint_indices(joints)
            contiguous = ids == list(range(ids[0], ids[-1] + 1))  # a slice indexes as a view, no gather
            self._joint_ids[key] = slice(ids[0], ids[-1] + 1) if contiguous else torch.tensor(ids, device=self.device)
        return self._joint_ids[key]

    def _sensor_index(self, names: tuple[str, ...]) -> torch.Tensor:
        """Columns of ``sensordata`` of the named sensors, one row of equal width per sensor."""
        m = self.model
        rows = []
        for name in names:
            s = name_to_id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)
            rows.append(list(range(m.sensor_adr[s], m.sensor_adr[s] + m.sensor_dim[s])))
        return torch.tensor(rows, device=self.device)

    def _base(self, state: PhysicsState) -> tuple[torch.Tensor, ...]:
        """Base position, orientation, world linear and body angular velocity."""
        n = state.qpos.shape[0]
        if self.floating_base:
            return state.qpos[:, 0:3], state.qpos[:, 3:7], state.qvel[:, 0:3], state.qvel[:, 3:6]
        zeros = torch.zeros(n, 3, device=self.device)
        quat = torch.zeros(n, 4, device=self.device)
        quat[:, 0] = 1.0
        return self.fixed_base_pos.expand(n, 3), quat, zeros, zeros

    def read(self, state: PhysicsState) -> RobotData:
        """Stage 3 of the step: named robot quantities from the raw backend state (row by row: the state of a
        subset of envs, ``PhysicsState.rows``, reads as those envs' rows)."""
        pos, quat, lin_w, ang_b = self._base(state)
        quat = lie.normalize(quat)
        gravity = torch.tensor(GRAVITY_W, device=self.device).expand_as(lin_w)
        yaw = lie.yaw_quat(quat)
        ground = self.terrain.height_at(pos[:, :2])
        task_origin = torch.stack((pos[:, 0], pos[:, 1], ground + self.task_frame_height), dim=-1)
        ee_pos = state.site_pos[:, self.ee_site]
        ee_quat = lie.quat_from_matrix(state.site_rot[:, self.ee_site])
        ee_vel = state.sensordata[:, self._ee_vel]  # (N, 2, 3): linear, angular (world)
        foot_pos = state.site_pos[:, self.foot_sites]
        foot_contact = state.sensordata[:, self._foot_contact]  # (N, F, 4): found, force by the foot
        robot_contact = state.sensordata[:, self._robot_contact][..., 1:4].norm(dim=-1)
        return RobotData(
            base_pos_w=pos,
            base_quat_w=quat,
            base_lin_vel_w=lin_w,
            base_lin_vel_b=lie.quat_apply_inv(quat, lin_w),
            base_ang_vel_b=ang_b,
            projected_gravity_b=lie.quat_apply_inv(quat, gravity),
            base_height=pos[:, 2] - ground,
            yaw_quat_w=yaw,
            roll_pitch_quat=lie.quat_mul(lie.quat_conj(yaw), quat),
            task_origin_w=task_origin,
            joint_pos=state.qpos[:, self.qpos_idx],
            joint_vel=state.qvel[:, self.qvel_idx],
            joint_torque=state.actuator_force,
            ee_pos_w=ee_pos,
            ee_quat_w=ee_quat,
            ee_lin_vel_w=ee_vel[:, 0],
            ee_ang_vel_w=ee_vel[:, 1],
            ee_pos_t=lie.quat_apply_inv(yaw, ee_pos - task_origin),
            ee_quat_t=lie.quat_mul(lie.quat_conj(yaw), ee_quat),
            foot_pos_w=foot_pos,
            foot_vel_w=state.sensordata[:, self._foot_vel],
            foot_height=foot_pos[..., 2] - self.terrain.height_at(foot_pos[..., :2]),
            foot_force_w=-foot_contact[..., 1:4],
            robot_contact_force=robot_contact,
            torso_contact_force=robot_contact[:, self._torso_contact],
            arm_contact_force=state.sensordata[:, self._arm_contact][..., 1:4].norm(dim=-1),
        )
