"""The tracking metrics (``deploy.metrics``, their one definition) of torch tensors, computed in torch."""

from __future__ import annotations

import torch

from deploy import metrics

from .arrays import TorchOps


def tracking_metrics(pos, quat, pos_des, quat_des, valid, dt: float) -> list[dict[str, float | None]]:
    """``deploy.metrics.tracking_metrics`` of (T, B, 3/4) tensors and a (T, B) mask, in their dtype."""
    return metrics.tracking_metrics(pos, quat, pos_des, quat_des, valid, dt, TorchOps(pos.device))


def velocities(pos: torch.Tensor, quat: torch.Tensor, dt: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Finite-difference linear and angular velocities (T, B, 3); the first step repeats the second."""
    return metrics.velocities(pos, quat, dt, TorchOps(pos.device))


def mean_rmse(err: torch.Tensor, valid: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Mean and root mean square over the first axis of ``err`` where ``valid`` (0 where none is)."""
    return metrics.mean_rmse(err, valid, TorchOps(err.device))
