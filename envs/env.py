"""The batched loco-manipulation environment: a scene, a physics backend and MDP managers
(docs/design.md, "The environment step").

``LocoManipEnv.step`` runs one 50 Hz control step for all envs, in this order, each stage in one place:
  1. actions -> joint position targets; on/off disturbances and pushes       (mdp.actions, mdp.randomization)
  2. physics: ``decimation`` substeps (``env.sim``, the paper's 8 x 2.5 ms) with (physics backend)
     the targets held (after any configured latency, mdp.actions.TargetDelay)
  3. read the state into named torch tensors                                  (scene.Scene.read)
  4. update what terms read: contact timers, air times, histories             (mdp.buffers; stage 1 records
     the step's action and the EE pose its twist command was made from)
  5. termination terms: terminated and time-outs                              (mdp.terminations)
  6. rewards per group                                                        (mdp.reward_manager)
  7. move the done envs on the terrain curriculum, reset them (terminated,    (mdp.curriculum,
     timed out or diverged): randomization, new state, action latency          mdp.randomization)
  8. commands advance / resample (the twist toward the next waypoint)         (mdp.commands)
  9. observations                                                             (mdp.observations)
The adapters (``envs.vec_env``, ``envs.gym_env``) give it the rsl-rl and gymnasium interfaces.
Every method that changes the env runs under ``torch.inference_mode`` (the env needs no autograd), so its
state is consistently made of inference tensors whether or not the caller is in inference mode.
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDict

import robots as robot_models
from deploy.ground import SPAWN_CLEARANCE, SPAWN_XY_JITTER  # the deploy loop spawns alike

from . import lie
from .env_cfg import EnvCfg
from .mdp import errors
from .mdp.actions import JointOffsetAction, TargetDelay, bad_actions
from .mdp.buffers import MdpBuffers
from .mdp.commands import CommandManager
from .mdp.curriculum import CurriculumManager
from .mdp.observations import ObservationManager
from .mdp.randomization import EventManager, RandomizedState, uniform
from .mdp.reward_manager import RewardManager
from .mdp.terminations import TerminationManager
from .mdp.terrain import make_terrain
from .physics import make_backend
from .physics.backend import PhysicsState
from .scene import RobotData, Scene

HEIGHT_TERM = "base_height"  # the termination term whose min_height the curriculum's torso-height ramp sets


class LocoManipEnv:
    """N envs of one task. Outputs of ``step``: observations, reward (N,), group rewards (N, G),
    terminated (N,), time-outs (N,), info (``log``: scalars for the logger; ``diverged``: (N,) envs reset
    after a simulation divergence or a non-finite action, neither terminated nor timed out). Done envs are
    already reset; with ``autoreset=False`` they are not (the caller resets: a ``gymnasium.Env``), and their
    step's observations are those of the state their episode ended in."""

    def __init__(self, cfg: EnvCfg, device: str = "cpu", autoreset: bool = True):
        self.cfg, self.device, self.autoreset = cfg, torch.device(device), autoreset
        self.num_envs = cfg.sim.num_envs
        if cfg.robot.name not in robot_models.ROBOTS:
            raise ValueError(f"unknown robot '{cfg.robot.name}'; valid: {sorted(robot_models.ROBOTS)}")
        self.robot_desc = robot_models.ROBOTS[cfg.robot.name]
        self.gen = torch.Generator(device=self.device).manual_seed(cfg.sim.seed)
        self._initial_override: tuple[torch.Tensor, torch.Tensor] | None = None  # set by reset(initial_state)
        self.terrain = make_terrain(cfg.terrain, cfg.sim.seed)
        self.scene = Scene(cfg, self.robot_desc, self.terrain, self.device)
        nthread = cfg.sim.nthread or None
        self.backend = make_backend(cfg.sim.backend, self.scene.model, self.num_envs, str(self.device), nthread)
        self.decimation = cfg.sim.decimation
        self.step_dt = self.decimation * float(self.scene.model.opt.timestep)  # [s] control period
        self.max_episode_length = math.ceil(cfg.sim.episode_length_s / self.step_dt)
        self._build_managers()
        self.episode_length = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.terminated = torch.zeros(self.num_envs, dtype=torch.bool, device=self.device)
        self.time_out = torch.zeros_like(self.terminated)
        self.num_diverged = 0  # envs reset after a simulation divergence, since construction
        self._vel_error_sum = torch.zeros(self.num_envs, device=self.device)
        self._ee_error_sum = torch.zeros(self.num_envs, device=self.device)
        self._ee_orient_error_sum = torch.zeros(self.num_envs, device=self.device)
        self._metric_steps = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)  # steps summed
        self.robot: RobotData = self.scene.read(self.backend.state)
        self.observations.compute(self, add_noise=False)  # fixes the groups' layout (observations.slices)
        self.randomization.startup()
        self.obs: TensorDict | None = None  # until the first reset

    def _build_managers(self) -> None:
        cfg, scene, n, dev, gen = self.cfg, self.scene, self.num_envs, self.device, self.gen
        desc = self.robot_desc
        self.action = JointOffsetAction(cfg.actions, scene.joint_ids("arm"), scene.joint_lower, scene.joint_upper,
                                        scene.default_joint_pos, desc.joint_values(cfg.actions.clamp, 1.0))
        self.target_delay = TargetDelay(cfg.actions.latency_steps, cfg.actions.latency_substeps, cfg.sim.decimation,
                                        n, desc.num_joints, dev)
        self.buffers = MdpBuffers(n, desc.num_joints, len(desc.feet), cfg.observations.history_length,
                                  cfg.terminations.contact_force, dev)
        self.commands = CommandManager(cfg.commands, desc.feet, n, scene.shoulder_b, scene.task_frame_height,
                                       self.step_dt, gen)
        self.observations = ObservationManager(cfg.observations, gen)
        self.rewards = RewardManager(dict(cfg.rewards), self.step_dt, n, dev)
        self.terminations = TerminationManager(cfg.terminations, n, dev)
        self.randomized = RandomizedState(self.backend, scene.foot_geoms, scene.base_body)
        self.randomization = EventManager(cfg.randomization, self)
        levels, tiles = self.terrain.tile_centers.shape[:2]
        self.curriculum = CurriculumManager(cfg.curriculum, cfg.terrain, levels, tiles, n, gen, dev,
                                            cfg.terminations.min_base_height)
        self._ramp_height()
        self.rewards.apply(cfg.curriculum.reward_changes)  # every scheduled change must resolve, fail now if not
        self.rewards.apply(self.curriculum.active_reward_changes())
        self.commands.apply(cfg.curriculum.command_changes)  # every scheduled change must load, fail now if not
        self.commands.apply(self.curriculum.active_command_changes())

    # ------------------------------------------------------------------------------------------ API
    @property
    def num_actions(self) -> int:
        return self.robot_desc.num_joints

    @property
    def reward_group_names(self) -> list[str]:
        return self.rewards.group_names

    def seed(self, seed: int) -> None:
        """Reseed the env's random stream (resets, commands, randomization, observation noise)."""
        self.gen.manual_seed(seed)

    @torch.inference_mode()
    def set_iteration(self, iteration: int) -> None:
        """The learning iteration, for the curricula (called by the runner once per iteration)."""
        self.curriculum.set_iteration(iteration)
        self._ramp_height()
        self.rewards.apply(self.curriculum.active_reward_changes())
        self.commands.apply(self.curriculum.active_command_changes())

    @torch.inference_mode()
    def reset(self, initial_state: tuple[torch.Tensor, torch.Tensor] | None = None) -> TensorDict:
        """Reset every env; returns the observations. ``initial_state`` = (qpos (N, nq), qvel (N, nv)) replaces
        the random initial state of this reset (an evaluation's chosen starts, ``sample_initial_states``)."""
        self._initial_override = initial_state
        try:
            self._reset_envs(torch.arange(self.num_envs, device=self.device))
        finally:
            self._initial_override = None
        return self.refresh_commands()

    @torch.inference_mode()
    def sample_initial_states(self, n: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
        """``n`` draws (qpos, qvel) of the reset distribution (default pose + joint noise, random yaw, on the
        tiles of envs 0..n-1 modulo N) from ``generator``: the same generator state gives the same states."""
        return self._initial_state(torch.arange(n, device=self.device) % self.num_envs, generator)

    @torch.inference_mode()
    def refresh_commands(self) -> TensorDict:
        """Recompute every command without advancing time, e.g. after an evaluation driver replaced the EE
        trajectory or the base command; returns the new observations."""
        self.commands.step(self.robot, torch.zeros(self.num_envs, dtype=torch.bool, device=self.device),
                           self.curriculum.use_control_frame)
        self.obs = self.observations.compute(self)
        return self.obs

    @torch.inference_mode()
    def step(self, actions: torch.Tensor):
        # 1. actions -> targets; disturbances. A broken action (non-finite or huge, mdp.actions.bad_actions) is a
        # divergence of its env: it is replaced by 0 for this step and the env is reset like a diverged one.
        actions = actions.to(self.device)
        bad_action = bad_actions(actions, self.cfg.actions.sigma)
        actions = self.action.observed(torch.where(bad_action.unsqueeze(-1), 0.0, actions))
        self.buffers.begin_step(actions, self.robot, self.commands.ee.waypoint_pos)
        targets = self.action.targets(actions, self.robot.joint_pos)
        self.randomization.step()
        # 2. physics (the targets that reach the drives this step: mdp.actions.TargetDelay)
        diverged = bad_action
        for held, substeps in self.target_delay.push(targets):
            diverged = diverged | self.backend.step(held, substeps)
        # 3. state
        self.robot = self.scene.read(_finite(self.backend.state, diverged))
        # 4. buffers
        self.buffers.update(self.robot, self.step_dt)
        self.episode_length += 1
        # 5. terminations
        # a fall on the last step is a termination, not a time-out (no bootstrap); a diverged env is neither
        self.terminated, self.time_out = self.terminations.compute(self, valid=~diverged)
        # 6. rewards
        reward, groups = self.rewards.compute(self, valid=~diverged)
        self._accumulate_metrics()
        # 7. resets: the terrain curriculum moves the finished episodes' envs, then they restart
        done = self.terminated | self.time_out | diverged
        ids = done.nonzero().squeeze(-1)
        if len(ids):
            self.curriculum.update_terrain(ids, self._vel_error_sum[ids] / self._metric_steps[ids].clamp_min(1),
                                           self.terminated[ids])
        log = self._end_episodes(ids)
        restarted = done if self.autoreset else torch.zeros_like(done)
        if self.autoreset:
            self._reset_envs(ids)
        self.num_diverged += int(diverged.sum())
        log["sim/diverged_envs"] = float(diverged.sum())
        # 8. commands
        self.commands.step(self.robot, ~restarted, self.curriculum.use_control_frame)
        # 9. observations
        self.obs = self.observations.compute(self)
        info = {"log": log, "diverged": diverged}
        return self.obs, reward, groups, self.terminated.clone(), self.time_out.clone(), info

    # ----------------------------------------------------------------------------------- internals
    def _ramp_height(self) -> None:
        """The torso-height termination term's min_height at the current iteration, when the curriculum ramps it
        (from curriculum.min_base_height_start to terminations.min_base_height, the term's own setting)."""
        if self.cfg.curriculum.min_base_height_start is not None:
            term = self.terminations.term(HEIGHT_TERM, "curriculum.min_base_height_start ramps")
            self.terminations.set_params(term, {"min_height": self.curriculum.min_base_height})

    def _accumulate_metrics(self) -> None:
        """Per-step tracking errors summed over the episode (logged at reset): the errors the rewards see
        (``mdp.errors``), |v_xy - v_hat_xy| [m/s], |EE position step error| [m], |EE orientation step error| [rad]."""
        self._vel_error_sum += errors.base_lin_vel_xy_error(self).norm(dim=-1)
        pos_error, orient_error = errors.ee_step_error(self)
        self._ee_error_sum += pos_error.norm(dim=-1)
        self._ee_orient_error_sum += orient_error.norm(dim=-1)
        self._metric_steps += 1

    def _episode_log(self, ids: torch.Tensor) -> dict:
        """Means over the finished episodes of ``ids`` of their per-step errors (over the steps they ran in
        this env, whatever their randomized initial episode length)."""
        steps = self._metric_steps[ids].clamp_min(1).float()
        return {
            "metrics/base_vel_error": (self._vel_error_sum[ids] / steps).mean(),
            "metrics/ee_pos_error": (self._ee_error_sum[ids] / steps).mean(),
            "metrics/ee_orient_error": (self._ee_orient_error_sum[ids] / steps).mean(),
            "metrics/episode_length_s": (steps * self.step_dt).mean(),
            "metrics/terminated": self.terminated[ids].float().mean(),
        }

    def _end_episodes(self, ids: torch.Tensor) -> dict:
        """Stage 7: the log entries of the episodes of ``ids`` that end now (their reward sums restart)."""
        log = self.curriculum.log()
        if len(ids):
            log.update(self._episode_log(ids))
            log.update(self.rewards.reset(ids))
            log.update(self.terminations.reset(ids))
        return log

    def _reset_envs(self, ids: torch.Tensor) -> None:
        """Stage 7: new episodes for ``ids`` (sorted)."""
        if len(ids) == 0:
            return
        self.rewards.reset(ids)
        self.randomization.reset(ids)
        override = self._initial_override
        qpos, qvel = self._initial_state(ids) if override is None else (override[0][ids], override[1][ids])
        self.backend.reset(ids, qpos, qvel)
        self.robot = self.robot.with_rows(ids, self.scene.read(self.backend.state.rows(ids)))  # the others as read
        self.target_delay.reset(ids, self.robot.joint_pos[ids])
        self.randomization.post_reset(ids)
        self.buffers.reset(ids, self.robot)
        self.curriculum.reset_frames(ids)
        self.commands.reset(ids, self.robot)
        self.episode_length[ids] = 0
        self._vel_error_sum[ids] = 0.0
        self._ee_error_sum[ids] = 0.0
        self._ee_orient_error_sum[ids] = 0.0
        self._metric_steps[ids] = 0

    def _initial_state(self, ids: torch.Tensor, gen: torch.Generator | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """Default pose with U(+-init_joint_noise) joint offsets; base on its terrain tile, random yaw."""
        n, cfg, dev, m = len(ids), self.cfg.robot, self.device, self.scene.model
        gen = self.gen if gen is None else gen
        qpos = torch.zeros(n, m.nq, device=dev)
        joints = self.scene.default_joint_pos + uniform((n, self.num_actions), -cfg.init_joint_noise,
                                                        cfg.init_joint_noise, gen, dev)
        qpos[:, self.scene.qpos_idx] = torch.clamp(joints, self.scene.joint_lower, self.scene.joint_upper)
        if self.scene.floating_base:
            level, tile = self.curriculum.level[ids], self.curriculum.tile[ids]
            center = self.terrain.tile_centers.to(dev)[level, tile]
            xy = center[:, :2] + uniform((n, 2), -SPAWN_XY_JITTER, SPAWN_XY_JITTER, gen, dev)
            if self.terrain.heights is None:
                xy = xy * 0.0  # a plane: every env at the origin of its own world
            clearance = 0.0 if self.terrain.heights is None else SPAWN_CLEARANCE
            ground = self.scene.terrain.height_at(xy)
            yaw = uniform((n,), -cfg.init_yaw_range, cfg.init_yaw_range, gen, dev)
            qpos[:, :2] = xy
            qpos[:, 2] = ground + self.robot_desc.spawn_base_height + clearance
            qpos[:, 3:7] = lie.quat_from_euler_xyz(torch.zeros_like(yaw), torch.zeros_like(yaw), yaw)
        return qpos, torch.zeros(n, m.nv, device=dev)


def _finite(state: PhysicsState, diverged: torch.Tensor) -> PhysicsState:
    """The state with diverged envs' rows zeroed, so that no NaN/inf reaches the MDP terms."""
    if not bool(diverged.any()):
        return state
    keep = ~diverged
    return PhysicsState(**{k: torch.where(keep.view(-1, *([1] * (v.dim() - 1))), v, 0.0)
                           for k, v in vars(state).items()})
