"""Gait phase, desired swing heights and desired contacts (SPEC 4.4).

A gait is (foot phase offsets, swing fraction d). With the gait phase phi advancing at ``frequency``,
foot f has phase theta_f = frac(phi - offset_f), i.e. offset_f is the phase at which foot f starts its
swing [decision: the sign that gives the listed sequences, e.g. the static walk LF, RH, RF, LH], and
    swing  while theta_f < d:  h_f = h_max sin(pi theta_f / d),  C_f = 0
    stance otherwise:          h_f = 0,                          C_f = 1
(the paper's h_max sin(2 pi theta_f) is the d = 1/2 case with negative lobes cut to stance).
Foot order LF, LH, RF, RH.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from ...env_cfg import GaitCfg


@dataclass(frozen=True)
class Gait:
    offsets: tuple[float, float, float, float]  # LF, LH, RF, RH phase offsets in cycles
    swing_fraction: float  # d: fraction of the cycle each foot swings


GAITS = {
    # static walk (the training gait): LF, RH, RF, LH swing one after the other
    "static_walk": Gait(offsets=(0.0, 0.75, 0.5, 0.25), swing_fraction=0.25),
    # trot (evaluation only): diagonal pairs LF+RH, then RF+LH
    "trot": Gait(offsets=(0.0, 0.5, 0.5, 0.0), swing_fraction=0.5),
    "stand": Gait(offsets=(0.0, 0.0, 0.0, 0.0), swing_fraction=0.0),
}


class GaitCommand:
    def __init__(self, cfg: GaitCfg, num_envs: int, dt: float, gen: torch.Generator, device: torch.device):
        self.cfg, self.dt, self.gen = cfg, dt, gen
        self.phase = torch.zeros(num_envs, device=device)  # phi in [0, 1)
        self.swing_height = torch.zeros(num_envs, 4, device=device)  # h_f [m]
        self.desired_contact = torch.ones(num_envs, 4, device=device)  # C_f
        self.stepping = torch.zeros(num_envs, dtype=torch.bool, device=device)  # the env's gait has swings
        self.set_gait(cfg.gait)

    def set_gait(self, name: str) -> None:
        """Command another gait (e.g. a trot to a policy trained on the static walk)."""
        if name not in GAITS:
            raise KeyError(f"unknown gait '{name}'; valid: {sorted(GAITS)}")
        gait = GAITS[name]
        self.offsets = torch.tensor(gait.offsets, device=self.phase.device)
        self.swing_fraction = gait.swing_fraction

    def reset(self, ids: torch.Tensor) -> None:
        if len(ids):
            self.phase[ids] = torch.rand(len(ids), generator=self.gen, device=self.phase.device)

    def step(self, advance: torch.Tensor, standing: torch.Tensor) -> None:
        """Advance the phase; envs in ``standing`` (N,) use the stand gait (all feet in stance)."""
        self.phase = torch.remainder(self.phase + advance * self.cfg.frequency * self.dt, 1.0)
        theta = torch.remainder(self.phase.unsqueeze(-1) - self.offsets, 1.0)
        d = self.swing_fraction
        swing = (theta < d) & ~standing.unsqueeze(-1) if d > 0 else torch.zeros_like(theta, dtype=torch.bool)
        height = self.cfg.swing_height * torch.sin(torch.pi * theta / max(d, 1e-6))
        self.swing_height = torch.where(swing, height, 0.0)
        self.desired_contact = (~swing).float()
        self.stepping = ~standing if d > 0 else torch.zeros_like(standing)
