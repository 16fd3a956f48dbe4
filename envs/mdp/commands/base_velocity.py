"""Base velocity command (v_x, v_y, w_z) in the base frame (docs/design.md, "Base velocity").

Each component ~ U(range), resampled every U(resample_range) s; with probability ``zero_probability`` a
resample is the zero command, so that the policy also learns to stand still.
"""

from __future__ import annotations

import torch

from ...env_cfg import BaseVelocityCfg


class BaseVelocityCommand:
    def __init__(self, cfg: BaseVelocityCfg, num_envs: int, dt: float, gen: torch.Generator, device: torch.device):
        self.dt, self.gen = dt, gen
        self.command = torch.zeros(num_envs, 3, device=device)  # (v_x [m/s], v_y [m/s], w_z [rad/s])
        self.time_left = torch.zeros(num_envs, device=device)  # [s] until the next resample
        self.set_cfg(cfg)
        self.fixed: torch.Tensor | None = None  # (3,) or (N, 3): a fixed command set by evaluation suites

    def set_cfg(self, cfg: BaseVelocityCfg) -> None:
        """New settings (a curriculum change): the next resamples draw from them."""
        self.cfg, device = cfg, self.command.device
        ranges = (cfg.lin_vel_x, cfg.lin_vel_y, cfg.ang_vel_z)
        self._low = torch.tensor([r[0] for r in ranges], device=device)
        self._high = torch.tensor([r[1] for r in ranges], device=device)

    def _resample(self, ids: torch.Tensor) -> None:
        n, device, cfg = len(ids), self.command.device, self.cfg
        u = torch.rand(n, 3, generator=self.gen, device=device)
        command = self._low + (self._high - self._low) * u
        zero = torch.rand(n, 1, generator=self.gen, device=device) < cfg.zero_probability
        self.command[ids] = torch.where(zero, 0.0, command)
        lo, hi = cfg.resample_range
        self.time_left[ids] = lo + (hi - lo) * torch.rand(n, generator=self.gen, device=device)

    def reset(self, ids: torch.Tensor) -> None:
        if len(ids):
            self._resample(ids)
        self._apply_fixed()

    def step(self, advance: torch.Tensor) -> None:
        self.time_left -= advance * self.dt
        due = (self.time_left <= 0).nonzero().squeeze(-1)
        if len(due):
            self._resample(due)
        self._apply_fixed()

    def _apply_fixed(self) -> None:
        if self.fixed is not None:
            self.command[:] = self.fixed

    @property
    def is_zero(self) -> torch.Tensor:
        """(N,) envs commanded to stand still."""
        return (self.command == 0).all(dim=-1)
