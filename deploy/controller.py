"""The onboard controller: an exported ONNX policy and the observation it needs, built from the robot
state as a robot's computer would (numpy + onnxruntime, no torch).

The export (``multicritic_ppo.export``) embeds the deployment card in the ONNX metadata: the env config
(robot, actions, the observation groups' term lists, commands, the gait table), the actor's observation
groups and the command frame at the policy's iteration. ``Controller`` builds each group from its term list
with the numpy terms of ``deploy.observations`` (the training env's ``envs.mdp.observations``), in the
training env's update order:
    tick k: obs_k from the state, the joint history q_{k-1..k-4}, the last action a_{k-1}, the commands
            -> a_k = policy(obs_k) -> targets clip(q_k + s clamp(a_k / sigma, -c, c))
            then history <- q_k, last action <- a_k, gait phase += f dt.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import mujoco
import numpy as np
import onnxruntime as ort

import robots

from . import fall, se3
from .ground import Ground, flat
from .observations import TERMS, EeObserved

CONTACT_THRESHOLD = 1.0  # [N] a foot is in contact above this vertical force (env.terminations.contact_force)
ACTION_LIMIT = 100.0  # [sigma_a] a larger action is a broken output (envs.mdp.actions.ACTION_LIMIT, tested equal)


def open_session(onnx_path: str) -> ort.InferenceSession:
    """onnxruntime's CPU session of an exported policy; a file it cannot load is a ``ValueError`` naming it."""
    try:
        return ort.InferenceSession(onnx_path, providers=["CPUExecutionProvider"])
    except Exception as err:  # noqa: BLE001 -- onnxruntime's own error types (InvalidProtobuf, Fail, ...)
        raise ValueError(f"{onnx_path} is not an ONNX model onnxruntime can load ({type(err).__name__}: "
                         f"{(str(err).strip().splitlines() or [repr(err)])[0]})") from err


@dataclass
class Card:
    """What the controller needs to know about the policy (read from the ONNX metadata)."""

    env: dict  # the training env config (plain data)
    obs_groups: list[str]  # the actor's observation groups, e.g. ["policy", "privileged"]
    use_control_frame: bool  # EE commands in the control frame C (else the base frame B)
    input_dim: int
    task: str | None = None  # the task it was trained on (None: an export that predates the field)
    iteration: int | None = None

    @property
    def controls(self) -> str:
        """What the policy's actions move: "whole body", or "legs" for a legs-only policy (env.actions.hold_arm:
        the arm held at its default pose)."""
        return "legs" if self.env["actions"].get("hold_arm", False) else "whole body"

    def describe(self) -> str:
        return (f"task {self.task or 'unknown'}, iteration {self.iteration if self.iteration is not None else '?'}, "
                f"controls the {self.controls}")

    @staticmethod
    def from_file(onnx_path: str) -> "Card":
        return Card.from_session(open_session(onnx_path))

    @staticmethod
    def from_session(session: ort.InferenceSession) -> "Card":
        meta = session.get_modelmeta().custom_metadata_map
        if "env_cfg" not in meta:
            raise ValueError("this ONNX file carries no deployment card: export it with play.py --export onnx")
        env = json.loads(meta["env_cfg"])
        if "groups" not in env["observations"] or "gaits" not in env["commands"]["gait"]:
            raise ValueError("this ONNX file's deployment card predates configured observation terms and gait "
                             "tables: export it again with play.py --export onnx")
        return Card(env=json.loads(meta["env_cfg"]), obs_groups=json.loads(meta["obs_groups"]),
                    use_control_frame=meta["use_control_frame"] == "true",
                    input_dim=int(session.get_inputs()[0].shape[1]), task=meta.get("task") or None,
                    iteration=int(meta["iteration"]) if meta.get("iteration", "").isdigit() else None)


class Controller:
    """Policy + observation builder for one robot (``model``/``data`` of a plain MuJoCo simulation)."""

    def __init__(self, onnx_path: str, model: mujoco.MjModel, dt: float = 0.02, ground: Ground | None = None):
        self.session = open_session(onnx_path)
        self.card = card = Card.from_session(self.session)
        env = card.env
        self.robot = robots.ROBOTS[env["robot"]["name"]]
        self.model, self.dt = model, dt
        self.ground = ground or flat()  # what a robot's terrain estimate would give: the height below a point
        self.bad_actions = 0  # non-finite or huge policy outputs, replaced by holding the joints
        r = self.robot
        self.default = np.array(r.default_pose(env["robot"].get("default_arm_pos")))
        self.lower, self.upper = np.array(r.joint_limits).T
        a = env["actions"]
        self.sigma = a["sigma"]
        # q_ref of each joint (envs.mdp.actions): the default pose where its group's reference is "default"
        self.from_default = np.full(r.num_joints, a.get("leg_reference", "current") == "default")
        self.from_default[r.joint_indices("arm")] = a.get("arm_reference", "current") == "default"
        self.scale = np.full(r.num_joints, a["leg_scale"])
        self.scale[r.joint_indices("arm")] = a["arm_scale"]
        self.clamp = np.array(r.joint_values(a.get("clamp") or {}, 1.0))  # c per joint (cards before it: 1)
        # env.actions.hold_arm (a legs-only policy): the arm targets its default pose, its actions observed as 0
        self.held = np.zeros(r.num_joints, dtype=bool)
        self.held[r.joint_indices("arm")] = a.get("hold_arm", False)
        self.history_length = env["observations"]["history_length"]
        ee = env["commands"]["ee"]
        self.max_lin, self.max_ang = ee["max_twist_lin"], ee["max_twist_ang"]
        self.task_height = ee["task_frame_height"] if ee["task_frame_height"] is not None else r.nominal_base_height
        g = env["commands"]["gait"]
        self.gait_freq, self.swing_height, self.stand_when_zero = g["frequency"], g["swing_height"], g["stand_when_zero_command"]
        self.gaits = g["gaits"]
        self.set_gait(g["gait"])
        self.groups = self._observation_groups(env["observations"]["groups"])
        self.floating = not env["robot"]["fixed_base"]
        self.fixed_base_pos = np.array([0.0, 0.0, env["robot"]["fixed_base_height"]])
        self._ids(model)
        self.reset_state()

    def _ids(self, m: mujoco.MjModel) -> None:
        r = self.robot
        self.qadr = np.array([m.joint(j).qposadr[0] for j in r.joint_names])
        self.dadr = np.array([m.joint(j).dofadr[0] for j in r.joint_names])
        self.ee_site = m.site(r.ee_site).id
        self.foot_geoms = [m.geom(g).id for g in r.foot_geoms]
        self.payload = m.body(r.ee_payload_body).id
        self.foot_contact = [m.sensor(s).adr[0] for s in r.foot_contact_sensors]
        torso_sensor = r.robot_contact_sensors[r.robot_contact_bodies.index(r.base_body)]
        self.torso_contact = m.sensor(torso_sensor).adr[0]  # found (1) + force (3)

    def _observation_groups(self, groups: dict) -> dict[str, list]:
        """The card's observation groups as (numpy term, params) lists; ``policy_clean`` is ``policy``."""
        out = {}
        for group in self.card.obs_groups:
            terms = groups["policy" if group == "policy_clean" else group]
            unknown = [t["func"] or name for name, t in terms.items() if (t["func"] or name) not in TERMS]
            if unknown:
                raise ValueError(f"observation terms {unknown} of group '{group}' have no numpy version in "
                                 f"deploy/observations.py (known: {', '.join(TERMS)})")
            out[group] = [(TERMS[t["func"] or name], t["params"]) for name, t in terms.items()]
        return out

    def set_gait(self, name: str) -> None:
        """Command a gait of the card's gait table (feet in the robot description's order)."""
        if name not in self.gaits:
            raise KeyError(f"unknown gait '{name}'; the card's table has {sorted(self.gaits)}")
        gait = self.gaits[name]
        self.offsets = np.array([gait["offsets"][f] for f in self.robot.feet])
        self.swing_fraction = gait["swing_fraction"]

    def reset_state(self, data: mujoco.MjData | None = None) -> None:
        """Fresh history (the current joints), zero last action, gait phase 0, commands at rest."""
        q = data.qpos[self.qadr].copy() if data is not None else self.default.copy()
        self.history = np.repeat(q[None], self.history_length, axis=0)
        self.last_action = np.zeros(len(self.default))
        self.phase = 0.0
        self.base_command = np.zeros(3)
        self.extra_commands: dict[str, np.ndarray] = {}  # further command terms' commands (deploy.observations.command)
        feet = len(self.robot.feet)
        self.air_time, self.in_contact = np.zeros(feet), np.zeros(feet, dtype=bool)
        if data is not None:  # the feet loaded at the reset state are in contact (as envs.mdp.buffers.reset)
            self.in_contact = self._foot_force_z(data) > CONTACT_THRESHOLD
        ee_pos, ee_quat = (self.ee_pose_t(data) if data is not None else (np.zeros(3), np.array([1.0, 0, 0, 0])))
        self.waypoint_pos, self.waypoint_quat = ee_pos, ee_quat
        self.goal_pos, self.goal_quat = ee_pos, ee_quat

    # ----------------------------------------------------------------------------------- robot state
    def base(self, data: mujoco.MjData):
        if self.floating:
            return data.qpos[0:3], se3.normalize(data.qpos[3:7]), data.qvel[0:3], data.qvel[3:6]
        return self.fixed_base_pos, np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3)

    def frames(self, data: mujoco.MjData):
        """Base pose, yaw quaternion and task-frame origin (task_height above the ground below the base)."""
        pos, quat, _, _ = self.base(data)
        ground = float(self.ground.height_at(pos[:2])) if self.floating else 0.0
        return pos, quat, se3.yaw_quat(quat), np.array([pos[0], pos[1], ground + self.task_height])

    def ee_pose_t(self, data: mujoco.MjData):
        _, _, yaw, origin = self.frames(data)
        ee_w = data.site_xpos[self.ee_site]
        q_w = se3.quat_from_matrix(data.site_xmat[self.ee_site].reshape(3, 3))
        return se3.quat_apply_inv(yaw, ee_w - origin), se3.quat_mul(se3.quat_conj(yaw), q_w)

    def fell(self, data: mujoco.MjData) -> bool:
        """The evaluation's fall (``deploy.fall``), the torso height above the ground below it; a fixed base
        never falls."""
        if not self.floating:
            return False
        roll, pitch = se3.roll_pitch(se3.normalize(data.qpos[3:7]))
        force = float(np.linalg.norm(data.sensordata[self.torso_contact + 1:self.torso_contact + 4]))
        return bool(fall.is_fall(self.base_height(data), roll, pitch, force))

    def base_height(self, data: mujoco.MjData) -> float:
        """Torso height above the ground below it [m]."""
        if not self.floating:
            return float(self.fixed_base_pos[2])
        return float(data.qpos[2] - self.ground.height_at(data.qpos[:2]))

    # -------------------------------------------------------------------------------------- commands
    def set_commands(self, base_velocity, waypoint_pos, waypoint_quat, goal_pos, goal_quat) -> None:
        """Base velocity (v_x, v_y, w_z) and the EE waypoint of the next tick and final goal, in T."""
        self.base_command = np.asarray(base_velocity, dtype=np.float64)
        self.waypoint_pos, self.waypoint_quat = np.asarray(waypoint_pos), np.asarray(waypoint_quat)
        self.goal_pos, self.goal_quat = np.asarray(goal_pos), np.asarray(goal_quat)

    def swing_heights(self) -> np.ndarray:
        """The gait's desired swing height per foot (envs.mdp.commands.gait)."""
        d = self.swing_fraction
        standing = self.stand_when_zero and not np.any(self.base_command)
        if d == 0 or standing:
            return np.zeros(len(self.offsets))
        theta = np.mod(self.phase - self.offsets, 1.0)
        return np.where(theta < d, self.swing_height * np.sin(np.pi * theta / d), 0.0)

    def ee_command_in_frame(self, data: mujoco.MjData) -> EeObserved:
        """EE twist command toward the waypoint, the goal and the waypoint pose, in the policy's command frame
        (envs.mdp.commands.manager)."""
        pos, quat, yaw, origin = self.frames(data)
        ee_pos, ee_quat = self.ee_pose_t(data)
        lin = _saturate((self.waypoint_pos - ee_pos) / self.dt, self.max_lin)
        ang = _saturate(se3.boxminus(self.waypoint_quat, ee_quat) / self.dt, self.max_ang)
        torso_above_t = np.array([0.0, 0.0, pos[2] - origin[2]])
        poses = [(self.goal_pos - torso_above_t, self.goal_quat), (self.waypoint_pos - torso_above_t, self.waypoint_quat)]
        if not self.card.use_control_frame:
            q_rp = se3.quat_mul(se3.quat_conj(yaw), quat)
            lin, ang = se3.quat_apply_inv(q_rp, lin), se3.quat_apply_inv(q_rp, ang)
            poses = [(se3.quat_apply_inv(q_rp, p), se3.quat_mul(se3.quat_conj(q_rp), q)) for p, q in poses]
        (goal_pos, goal_quat), (wp_pos, wp_quat) = poses
        return EeObserved(lin, ang, goal_pos, se3.quat_canonical(goal_quat), wp_pos, se3.quat_canonical(wp_quat))

    # ---------------------------------------------------------------------------------- observation
    def observation(self, data: mujoco.MjData) -> np.ndarray:
        """The actor's input: its groups' terms, in the card's order."""
        self.ee_observed = self.ee_command_in_frame(data)  # once per tick, read by two terms (as the env's stage 8)
        parts = [term(self, data, **params) for g in self.card.obs_groups for term, params in self.groups[g]]
        obs = np.concatenate(parts).astype(np.float32)
        if obs.shape[0] != self.card.input_dim:
            raise ValueError(f"built {obs.shape[0]} observations for a policy of {self.card.input_dim}")
        return obs

    # ------------------------------------------------------------------------------------------ act
    def act(self, data: mujoco.MjData) -> np.ndarray:
        """One control tick: joint position targets (18,) for the current state."""
        obs = self.observation(data)
        action = self.session.run(["actions"], {"obs": obs[None]})[0][0].astype(np.float64)
        if not (np.isfinite(action) & (np.abs(action) <= ACTION_LIMIT * self.sigma)).all():
            self.bad_actions += 1  # a broken policy output (as envs.mdp.actions.bad_actions): hold the joints
            action = np.zeros_like(action)
        action[self.held] = 0.0
        q = data.qpos[self.qadr].copy()
        reference = np.where(self.from_default, self.default, q)  # q_ref (envs.mdp.actions)
        offset = self.scale * np.clip(action / self.sigma, -self.clamp, self.clamp)
        targets = np.clip(reference + offset, self.lower, self.upper)
        targets[self.held] = self.default[self.held]
        self.history = np.roll(self.history, 1, axis=0)
        self.history[0] = q
        self.last_action = action
        self.phase = float(np.mod(self.phase + self.gait_freq * self.dt, 1.0))
        return targets

    def _foot_force_z(self, data: mujoco.MjData) -> np.ndarray:
        """Vertical contact force on each foot [N] (world z, from the contact sensors)."""
        return -np.array([data.sensordata[a + 3] for a in self.foot_contact])

    def update_contacts(self, data: mujoco.MjData, threshold: float = CONTACT_THRESHOLD) -> None:
        """Foot contact state and air time after a tick (for teachers that observe them)."""
        contact = self._foot_force_z(data) > threshold
        self.air_time = np.where(contact, 0.0, self.air_time + self.dt)
        self.in_contact = contact


def _saturate(x: np.ndarray, limit: float | None) -> np.ndarray:
    if limit is None:
        return x
    n = np.linalg.norm(x)
    return x * (limit / max(n, limit))
