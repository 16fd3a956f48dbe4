"""rsl-rl adapter: the environment as an ``rsl_rl.env.VecEnv`` (docs/design.md, "The environment step").

step(actions) -> (observations TensorDict, reward (N,), dones (N,), extras) with
    extras["time_outs"]           (N,) truncations, bootstrapped by every critic
    extras["reward_groups"]       (N, G) per-group rewards whose sum over G is the reward
    extras["reward_group_names"]  the G group names, in column order (one critic each)
    extras["log"]                 scalars for rsl-rl's logger (keys with "/" are logged as they are)
The summed reward keeps the stock rsl-rl contract, so the stock runner, logger and distillation work
unchanged; the multi-critic algorithm reads the groups from the extras.
"""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from cfg.loader import to_dict

from .env import LocoManipEnv


class RslRlVecEnv(VecEnv):
    def __init__(self, env: LocoManipEnv):
        self.env = env
        self.num_envs = env.num_envs
        self.num_actions = env.num_actions
        self.max_episode_length = env.max_episode_length
        self.device = env.device
        self.cfg = to_dict(env.cfg)
        self.reward_group_names = list(env.reward_group_names)

    @property
    def episode_length_buf(self) -> torch.Tensor:
        return self.env.episode_length

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        # rsl-rl randomizes the initial episode lengths by assignment; write into the env's buffer
        self.env.episode_length.copy_(value.to(self.env.episode_length))

    def get_observations(self) -> TensorDict:
        return self.env.obs if self.env.obs is not None else self.env.reset()

    def reset(self) -> TensorDict:
        return self.env.reset()

    def action_indices(self, joints) -> list[int]:
        """The action indices of a joint selection by name (actions are in actuator order: ``RobotDescription.
        joint_indices``, e.g. "arm", "legs" or joint-name regular expressions)."""
        return self.env.robot_desc.joint_indices(joints)

    def control_frame_at(self, iteration: int) -> bool:
        """Whether a policy trained to ``iteration`` is commanded in the control frame (else the base frame)."""
        return self.env.curriculum.control_frame_at(iteration)

    def env_state(self) -> dict[str, torch.Tensor]:
        """The env's training state that a checkpoint keeps (the terrain curriculum's levels)."""
        return self.env.curriculum.state_dict()

    def load_env_state(self, state: dict) -> str | None:
        return self.env.curriculum.load_state_dict(state)

    def set_learning_iteration(self, iteration: int) -> None:
        """Tell the curricula the learning iteration (the multi-critic runner calls this)."""
        self.env.set_iteration(iteration)

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        if self.env.obs is None:
            self.env.reset()
        obs, reward, groups, terminated, time_out, info = self.env.step(actions)
        dones = terminated | time_out | info["diverged"]
        extras = {
            "time_outs": time_out,
            "reward_groups": groups,
            "reward_group_names": self.reward_group_names,
            "log": info["log"],
        }
        return obs, reward, dones, extras
