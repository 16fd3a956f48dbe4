"""Tracking metrics of an evaluation run, from sampled desired and measured EE poses
(docs/design.md, "Evaluation protocol").

Over the valid steps k of a run (trajectory phase, before any fall), with poses in the task frame T:
    dr         mean |r_k - r_des,k|                  [m]
    dtheta     mean angle(q_k, q_des,k)               [deg]
    dr_dot     mean |v_k - v_des,k|                   [m/s]    v_k = (r_k - r_k-1) / dt
    dtheta_dot mean |w_k - w_des,k|                   [rad/s]  w_k = (q_k boxminus q_k-1) / dt
and the root mean squares of the same errors (``*_rmse``); ``dr_max`` the largest position error.
"""

from __future__ import annotations

import math

import torch

from .. import lie


def _velocities(pos: torch.Tensor, quat: torch.Tensor, dt: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Finite-difference linear and angular velocities (T, B, 3); the first step repeats the second."""
    v = (pos[1:] - pos[:-1]) / dt
    w = lie.boxminus(quat[1:], quat[:-1]) / dt
    return torch.cat((v[:1], v)), torch.cat((w[:1], w))


def _mean_rmse(err: torch.Tensor, valid: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    count = valid.sum(0).clamp_min(1)
    err = torch.where(valid, err, 0.0)
    return err.sum(0) / count, (err.pow(2).sum(0) / count).sqrt()


def tracking_metrics(pos, quat, pos_des, quat_des, valid, dt: float) -> list[dict[str, float]]:
    """One dict per run (column B) from (T, B, 3/4) samples and a (T, B) mask of the steps to score."""
    v, w = _velocities(pos, quat, dt)
    v_des, w_des = _velocities(pos_des, quat_des, dt)
    errors = {
        "dr": (pos - pos_des).norm(dim=-1),
        "dtheta": lie.quat_angle(quat, quat_des) * (180.0 / math.pi),
        "dr_dot": (v - v_des).norm(dim=-1),
        "dtheta_dot": (w - w_des).norm(dim=-1),
    }
    # the first valid step's finite difference reaches back before the scored window: drop it
    first = valid & ~torch.cat((torch.zeros_like(valid[:1]), valid[:-1]))
    vel_valid = valid & ~first
    out = [dict() for _ in range(pos.shape[1])]
    for name, err in errors.items():
        mean, rmse = _mean_rmse(err, vel_valid if name.endswith("_dot") else valid)
        for b in range(pos.shape[1]):
            out[b][name], out[b][f"{name}_rmse"] = float(mean[b]), float(rmse[b])
    dr_max = torch.where(valid, errors["dr"], 0.0).max(dim=0).values
    for b in range(pos.shape[1]):
        out[b]["dr_max"] = float(dr_max[b])
    return out
