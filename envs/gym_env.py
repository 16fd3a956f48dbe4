"""gymnasium adapter: the environment as a natively batched ``gymnasium.vector.VectorEnv``.

    import envs, gymnasium
    venv = gymnasium.make_vec("AnymalDArm-v0", num_envs=64)      # or "envs:AnymalDArm-v0" without the import

Observations are dicts of numpy arrays {"policy": (N, 155), "privileged": (N, 32)}; actions (N, 18) in
the declared box [-sigma_a, sigma_a] (larger values are clamped by the action term). Done envs reset
inside ``step`` (autoreset mode SAME_STEP): the returned observation is the first of the new episode and
the last observation of the finished one is not returned. A diverged simulation ends its episode as a
truncation. ``infos["reward_groups"]`` (N, G) splits the reward by group.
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


class LocoManipVectorEnv(VectorEnv):
    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, task: str, num_envs: int, device: str = "cpu", overrides: Sequence[str] = ()):
        cfg = load_task(task, [*overrides, f"env.sim.num_envs={int(num_envs)}"])
        self.env = LocoManipEnv(cfg.env, device=device)
        self.num_envs = self.env.num_envs
        dims = {g: max(s.stop for s in terms.values()) for g, terms in self.env.observations.slices.items()}
        if cfg.env.observations.clean_copy:
            dims["policy_clean"] = dims["policy"]
        self.single_observation_space = spaces.Dict({
            name: spaces.Box(-np.inf, np.inf, (dim,), np.float32) for name, dim in dims.items()
        })
        sigma = cfg.env.actions.sigma
        self.single_action_space = spaces.Box(-sigma, sigma, (self.env.num_actions,), np.float32)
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
        infos = {"reward_groups": groups.cpu().numpy(), "log": {k: float(v) for k, v in info["log"].items()}}
        return (_numpy(obs), reward.cpu().numpy(), terminated.cpu().numpy(), truncated.cpu().numpy(), infos)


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
            gymnasium.register(id=spec.gym_id, vector_entry_point="envs.gym_env:make_vector_env",
                               kwargs={"task": name})
