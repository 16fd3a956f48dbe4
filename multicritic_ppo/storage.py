"""Rollout storage with per-group rewards, values and returns (docs/design.md, "Multi-critic PPO").

On top of rsl-rl's ``RolloutStorage`` (whose ``rewards`` keep the summed reward, so the stock pieces that
read it still work):
    group_rewards (T, N, G)   r_t,g, including the time-out bootstrap of group g
    values        (T, N, G)   V_g(s_t)
    returns       (T, N, G)   GAE returns per group, the targets of critic g
    group_advantages (T, N, G) per-group GAE advantages before normalisation
    advantages    (T, N, 1)   A = sum_g w_g (A_g - mean A_g) / (std A_g + eps): the surrogate's advantage
                              (w_g = 1, the paper's sum, unless ``group_weights`` names group g)
The stock mini-batch generator then yields values and returns of shape (B, G) and advantages (B, 1);
``current_batch`` is the mini-batch it yielded last (read by ``MultiCriticPPO``'s per-critic loss record).
"""

from __future__ import annotations

from collections.abc import Generator

import torch
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict


class MultiCriticRolloutStorage(RolloutStorage):
    class Transition(RolloutStorage.Transition):
        def __init__(self) -> None:
            super().__init__()
            self.group_rewards: torch.Tensor | None = None  # (N, G)

    def __init__(self, num_envs: int, num_transitions_per_env: int, obs: TensorDict, actions_shape,
                 num_groups: int, device: str = "cpu") -> None:
        super().__init__("rl", num_envs, num_transitions_per_env, obs, actions_shape, device)
        self.num_groups = num_groups
        shape = (num_transitions_per_env, num_envs, num_groups)
        self.group_rewards = torch.zeros(shape, device=self.device)
        self.values = torch.zeros(shape, device=self.device)
        self.returns = torch.zeros(shape, device=self.device)
        self.group_advantages = torch.zeros(shape, device=self.device)
        self.current_batch: RolloutStorage.Batch | None = None

    @classmethod
    def like(cls, storage: RolloutStorage, num_groups: int) -> "MultiCriticRolloutStorage":
        """A multi-critic storage of the same sizes, observations and actions as a stock RL storage."""
        if storage.training_type != "rl":
            raise ValueError(f"a multi-critic storage replaces an 'rl' storage, not '{storage.training_type}'")
        return cls(storage.num_envs, storage.num_transitions_per_env, storage.observations[0],
                   storage.actions_shape, num_groups, storage.device)

    def add_transition(self, transition: "MultiCriticRolloutStorage.Transition") -> None:
        self.group_rewards[self.step].copy_(transition.group_rewards)
        super().add_transition(transition)

    def mini_batch_generator(self, num_mini_batches: int, num_epochs: int = 8) -> Generator[RolloutStorage.Batch]:
        """The stock generator, remembering the mini-batch being trained on in ``current_batch``."""
        for batch in super().mini_batch_generator(num_mini_batches, num_epochs):
            self.current_batch = batch
            yield batch
        self.current_batch = None
