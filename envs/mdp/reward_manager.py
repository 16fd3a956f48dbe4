"""The reward manager: resolves the configured terms, weights them, sums them per group (one per critic).

Step reward of a term (the ONE place where weights, group scales and dt are applied):
    r_k = weight_k * scale_group(k) * value_k * dt
Group reward R_g = sum of its terms; the env's reward is sum_g R_g. A term whose weight (or group scale) is 0
is not evaluated (its r_k is 0: a term scheduled in later costs nothing before). Per-episode sums of every r_k are
logged at reset as ``reward/<group>/<term>`` (mean over the envs that reset). ``apply`` sets the terms to
their configuration changed by a list of ``RewardChangeCfg`` (the curriculum manager's reward schedule).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import torch

from cfg.loader import closest

from ..env_cfg import RewardChangeCfg, RewardGroupCfg
from . import rewards as reward_terms
from .terms import TermManager

if TYPE_CHECKING:
    from ..env import LocoManipEnv


class RewardManager(TermManager):
    """The reward terms of every group (``terms``, named "<group>/<term>"), in configuration order."""

    module = reward_terms

    def __init__(self, groups: dict[str, RewardGroupCfg], dt: float, num_envs: int, device: torch.device):
        super().__init__()
        if not groups:
            raise ValueError("rewards: at least one group is needed")
        self.group_names = list(groups)
        self._factors = []  # group scale * dt per term
        group_index = []
        for g, (group_name, group) in enumerate(groups.items()):
            for term_name, term in group.terms.items():
                self.add(term_name, term, f"rewards.{group_name}.terms.{term_name}", name=f"{group_name}/{term_name}")
                self._factors.append(group.scale * dt)
                group_index.append(g)
        self._applied: tuple = ()  # the changes the terms carry now
        self.weights = torch.tensor([t.cfg.weight * f for t, f in zip(self.terms, self._factors)], device=device)
        self.group_index = torch.tensor(group_index, device=device)
        self._active = self._nonzero(self.weights)
        self.episode_sums = torch.zeros(num_envs, len(self.terms), device=device)
        self.last_terms = torch.zeros(num_envs, len(self.terms), device=device)  # r_k of the last step

    def apply(self, changes: Sequence[RewardChangeCfg]) -> None:
        """Every term as configured, then each change in order: its weight (if given) and its params
        merged over the term's; unknown terms and parameters fail with the closest names. Nothing to do
        (the env calls it every iteration) when the changes are those applied last."""
        if tuple(changes) == self._applied:
            return
        weights = [t.cfg.weight for t in self.terms]
        params: list[dict] = [{} for _ in self.terms]
        for change in changes:
            if change.term not in self.term_names:
                raise ValueError(f"curriculum.reward_changes: no reward term '{change.term}'; closest: "
                                 f"{closest(change.term, self.term_names)}")
            k = self.term_names.index(change.term)
            weights[k] = weights[k] if change.weight is None else change.weight
            params[k].update(change.params)
        for k, term in enumerate(self.terms):
            self.set_params(term, params[k])
            self.weights[k] = weights[k] * self._factors[k]
        self._active = self._nonzero(self.weights)
        self._applied = tuple(changes)

    @staticmethod
    def _nonzero(weights: torch.Tensor) -> list[int]:
        """The terms to evaluate: those with a nonzero factor weight * scale * dt."""
        return (weights != 0).nonzero().squeeze(-1).tolist()

    @property
    def num_groups(self) -> int:
        return len(self.group_names)

    def compute(self, env: "LocoManipEnv", valid: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """Total reward (N,) and group rewards (N, G) of this step; envs not ``valid`` get 0."""
        values = torch.zeros_like(self.last_terms)
        for k in self._active:
            term = self.terms[k]
            values[:, k] = term.func(env, **term.params)
        weighted = values * self.weights
        if valid is not None:
            weighted = torch.where(valid.unsqueeze(-1), weighted, 0.0)
        self.last_terms = weighted
        self.episode_sums += weighted
        groups = torch.zeros(weighted.shape[0], self.num_groups, device=weighted.device)
        groups.index_add_(1, self.group_index, weighted)
        return groups.sum(dim=1), groups

    def reset(self, ids: torch.Tensor) -> dict[str, torch.Tensor]:
        """Episode sums of the envs ``ids`` for logging; zeroes them."""
        if len(ids) == 0:
            return {}
        means = self.episode_sums[ids].mean(dim=0)
        self.episode_sums[ids] = 0.0
        return {f"reward/{name}": means[k] for k, name in enumerate(self.term_names)}
