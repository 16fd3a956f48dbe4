"""gymnasium adapters: one env of a task as a ``gymnasium.Env``, and the natively batched
``gymnasium.vector.VectorEnv``; every task is registered under its gym id with both entry points.

    import envs, gymnasium
    env = gymnasium.make("AnymalDArmStand-v0")                  # or "envs:AnymalDArmStand-v0" without the import
    venv = gymnasium.make_vec("AnymalDArm-v0", num_envs=64)
    env = gymnasium.make("AnymalDArmStand-v0", overrides=["env.randomization.enabled=false"], device="cpu")

Observations are dicts of numpy float32 arrays {"policy": (155,), "privileged": (32,)} ((N, 155), (N, 32) batched);
actions (18,) ((N, 18)) in the declared box [-sigma_a c_j, sigma_a c_j] (c_j: env.actions.clamp, 1 by default;
larger values are clamped by the action term).
``reset(seed=s)`` reseeds the env's random stream, so a seeded reset and the steps after it repeat exactly
(``gymnasium.utils.env_checker.check_env`` passes: tests/envs/test_gym_env.py). The single env ends an episode
as gymnasium's ``Env`` does: the step that terminates or truncates returns the observation of that state and the
caller resets. The vector env resets done envs inside ``step`` (autoreset mode SAME_STEP): the returned
observation is the first of the new episode and the last observation of the finished one is not returned. A
diverged simulation ends its episode as a truncation. ``info["reward_groups"]`` ((G,) or (N, G)) splits the
reward by group; ``info["log"]`` holds the env's logged scalars.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium
import numpy as np
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .env import LocoManipEnv
from .tasks import load_task


def _numpy(obs) -> dict[str, np.ndarray]:
    return {k: v.detach().cpu().numpy() for k, v in obs.items()}


def _log(info: dict) -> dict[str, float]:
    return {k: float(v) for k, v in info["log"].items()}


def _make(task: str, num_envs: int, device: str, overrides: Sequence[str], autoreset: bool):
    """The env of ``task`` and the spaces of one of its envs: (env, observation space, action space)."""
    cfg = load_task(task, [*overrides, f"env.sim.num_envs={int(num_envs)}"])
    env = LocoManipEnv(cfg.env, device=device, autoreset=autoreset)
    dims = {g: max(s.stop for s in terms.values()) for g, terms in env.observations.slices.items()}
    if cfg.env.observations.clean_copy:
        dims["policy_clean"] = dims["policy"]
    observation_space = spaces.Dict({name: spaces.Box(-np.inf, np.inf, (dim,), np.float32)
                                     for name, dim in dims.items()})
    high = (env.action.sigma * env.action.clamp).cpu().numpy().astype(np.float32)  # sigma_a c_j per joint
    return env, observation_space, spaces.Box(-high, high, (env.num_actions,), np.float32)


class LocoManipGymEnv(gymnasium.Env):
    """One env of a task (a 1-env ``LocoManipEnv`` that does not reset itself)."""

    metadata = {"render_modes": []}

    def __init__(self, task: str, device: str = "cpu", overrides: Sequence[str] = ()):
        self.env, self.observation_space, self.action_space = _make(task, 1, device, overrides, autoreset=False)
        self.reward_group_names = list(self.env.reward_group_names)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.env.seed(int(seed))
        return {k: v[0] for k, v in _numpy(self.env.reset()).items()}, {}

    def step(self, action):
        action = torch.as_tensor(np.asarray(action, dtype=np.float32), device=self.env.device).reshape(1, -1)
        obs, reward, groups, terminated, time_out, info = self.env.step(action)
        truncated = bool(time_out[0] | info["diverged"][0])
        infos = {"reward_groups": groups[0].cpu().numpy(), "log": _log(info)}
        return {k: v[0] for k, v in _numpy(obs).items()}, float(reward[0]), bool(terminated[0]), truncated, infos


class LocoManipVectorEnv(VectorEnv):
    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, task: str, num_envs: int, device: str = "cpu", overrides: Sequence[str] = ()):
        self.env, self.single_observation_space, self.single_action_space = _make(task, num_envs, device, overrides,
                                                                                  autoreset=True)
        self.num_envs = self.env.num_envs
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.reward_group_names = list(self.env.reward_group_names)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self.env.seed(int(seed))
        return _numpy(self.env.reset()), {}

    def step(self, actions):
        actions = torch.as_tensor(np.asarray(actions), dtype=torch.float32, device=self.env.device)
        obs, reward, groups, terminated, time_out, info = self.env.step(actions)
        truncated = time_out | info["diverged"]
        infos = {"reward_groups": groups.cpu().numpy(), "log": _log(info)}
        return (_numpy(obs), reward.cpu().numpy(), terminated.cpu().numpy(), truncated.cpu().numpy(), infos)


def make_env(task: str, device: str = "cpu", overrides: Sequence[str] = (), **kwargs) -> LocoManipGymEnv:
    """gymnasium's ``entry_point`` for the registered tasks."""
    if kwargs:
        raise TypeError(f"unexpected arguments {sorted(kwargs)}; valid: task, device, overrides")
    return LocoManipGymEnv(task, device=device, overrides=overrides)


def make_vector_env(task: str, num_envs: int = 1, device: str = "cpu", overrides: Sequence[str] = (),
                    **kwargs) -> LocoManipVectorEnv:
    """gymnasium's ``vector_entry_point`` for the registered tasks."""
    if kwargs:
        raise TypeError(f"unexpected arguments {sorted(kwargs)}; valid: task, num_envs, device, overrides")
    return LocoManipVectorEnv(task, num_envs, device=device, overrides=overrides)


def register_tasks(tasks) -> None:
    """Register every task with gymnasium under its gym id (idempotent)."""
    for name in tasks.names():
        spec = tasks.get(name)
        if spec.gym_id not in gymnasium.registry:
            gymnasium.register(id=spec.gym_id, entry_point="envs.gym_env:make_env",
                               vector_entry_point="envs.gym_env:make_vector_env", kwargs={"task": name})
