"""Gait phase, desired swing heights and desired contacts (docs/design.md, "Gait").

A gait is (foot phase offsets, swing fraction d), from the configured gait table (``GaitCfg.gaits``, one
per task; the deployment card carries it). With the gait phase phi advancing at ``frequency``,
foot f has phase theta_f = frac(phi - offset_f), i.e. offset_f is the phase at which foot f starts its
swing [decision: the sign that gives the listed sequences, e.g. the static walk LF, RH, RF, LH], and
    swing  while theta_f < d:  h_f = h_max sin(pi theta_f / d),  C_f = 0
    stance otherwise:          h_f = 0,                          C_f = 1
(the paper's h_max sin(2 pi theta_f) is the d = 1/2 case with negative lobes cut to stance).
Feet in the robot description's order; the table names them.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

from ...env_cfg import GaitCfg, GaitShapeCfg


def foot_offsets(gait: GaitShapeCfg, feet: Sequence[str], name: str) -> list[float]:
    """The gait's phase offsets in the order of ``feet``; the table must name exactly those feet."""
    if set(gait.offsets) != set(feet):
        raise ValueError(f"gait '{name}' gives offsets for feet {sorted(gait.offsets)}, the robot's feet are "
                         f"{list(feet)}")
    return [float(gait.offsets[f]) for f in feet]


class GaitCommand:
    def __init__(self, cfg: GaitCfg, feet: Sequence[str], num_envs: int, dt: float, gen: torch.Generator,
                 device: torch.device):
        self.cfg, self.feet, self.dt, self.gen = cfg, tuple(feet), dt, gen
        for name, gait in cfg.gaits.items():  # every gait of the table must fit the robot, fail now if not
            foot_offsets(gait, self.feet, name)
        self.phase = torch.zeros(num_envs, device=device)  # phi in [0, 1)
        self.swing_height = torch.zeros(num_envs, len(feet), device=device)  # h_f [m]
        self.desired_contact = torch.ones(num_envs, len(feet), device=device)  # C_f
        self.stepping = torch.zeros(num_envs, dtype=torch.bool, device=device)  # the env's gait has swings
        self.set_gait(cfg.gait)

    def set_gait(self, name: str) -> None:
        """Command another gait (e.g. a trot to a policy trained on the static walk)."""
        if name not in self.cfg.gaits:
            raise KeyError(f"unknown gait '{name}'; valid: {sorted(self.cfg.gaits)}")
        gait = self.cfg.gaits[name]
        self.offsets = torch.tensor(foot_offsets(gait, self.feet, name), device=self.phase.device)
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
