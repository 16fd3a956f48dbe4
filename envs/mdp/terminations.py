"""Terminations and time-outs (docs/design.md, "Terminations"): term functions ``f(env, **params) -> (N,) bool``
listed in ``env.terminations.terms`` (name -> function, parameters, ``time_out``) and the manager that combines
them.

Default terms (their parameters are the section's settings, ``envs.env_cfg.TERMINATION_SETTINGS``):
    torso_contact  torso contact force > threshold                 (contact_force; listed unless torso_contact: false)
    base_tilt      |roll| or |pitch| > max_roll_pitch
    base_height    torso height above the ground < min_height      (min_base_height; the curriculum manager may ramp
                                                                     it, envs.mdp.curriculum)
    time_out       episode length >= max episode length            (time_out: true)
terminated = OR of the terms that are not time-outs; time_out = OR of the time-out terms and not terminated (a fall
on the last step is a termination, not a truncation: every critic bootstraps a truncation). A welded torso
(fixed-base task) never falls: the torso terms are false. A diverged simulation is neither: the env resets it and
counts it, and its step carries no reward. At reset the manager logs ``termination/<term>``: the fraction of
the episodes ending there that the term ended.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

import torch

from .. import lie
from ..env_cfg import TerminationsCfg
from .terms import TermManager

if TYPE_CHECKING:
    from ..env import LocoManipEnv


def _torso(env: "LocoManipEnv", fell: torch.Tensor) -> torch.Tensor:
    """``fell`` where the torso floats, false where it is welded."""
    return fell if env.scene.floating_base else torch.zeros_like(fell)


def torso_contact(env: "LocoManipEnv", threshold: float) -> torch.Tensor:
    """The torso touches something with a force above ``threshold`` [N]."""
    return _torso(env, env.robot.torso_contact_force > threshold)


def base_tilt(env: "LocoManipEnv", max_roll_pitch: float) -> torch.Tensor:
    """|roll| or |pitch| of the torso above ``max_roll_pitch`` [rad]."""
    return _torso(env, (lie.roll_pitch(env.robot.base_quat_w).abs() > max_roll_pitch).any(dim=-1))


def base_height(env: "LocoManipEnv", min_height: float) -> torch.Tensor:
    """The torso below ``min_height`` [m] above the ground."""
    return _torso(env, env.robot.base_height < min_height)


def time_out(env: "LocoManipEnv") -> torch.Tensor:
    """The episode has run its length (``env.sim.episode_length_s``)."""
    return env.episode_length >= env.max_episode_length


class TerminationManager(TermManager):
    """The termination terms; ``compute`` gives this step's terminated and time-out flags (N,) each."""

    module = sys.modules[__name__]

    def __init__(self, cfg: TerminationsCfg, num_envs: int, device: torch.device):
        super().__init__()
        for name, term in cfg.effective_terms().items():
            self.add(name, term, f"terminations.terms.{name}")
        self.is_time_out = torch.tensor([t.cfg.time_out for t in self.terms], dtype=torch.bool, device=device)
        self.ended = torch.zeros(num_envs, len(self.terms), dtype=torch.bool, device=device)  # by term, last step

    def compute(self, env: "LocoManipEnv", valid: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """(terminated, time_out) of this step; envs not ``valid`` (diverged) neither."""
        for k, term in enumerate(self.terms):
            self.ended[:, k] = term.func(env, **term.params)
        if valid is not None:
            self.ended &= valid.unsqueeze(-1)
        terminated = self.ended[:, ~self.is_time_out].any(dim=-1)
        self.ended[:, self.is_time_out] &= ~terminated.unsqueeze(-1)
        return terminated, self.ended[:, self.is_time_out].any(dim=-1)

    def reset(self, ids: torch.Tensor) -> dict[str, torch.Tensor]:
        """The fraction of the episodes of ``ids`` (ending now) that each term ended."""
        if len(ids) == 0:
            return {}
        fractions = self.ended[ids].float().mean(dim=0)
        return {f"termination/{t.name}": fractions[k] for k, t in enumerate(self.terms)}
