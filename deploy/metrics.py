"""Tracking metrics of an evaluation run (docs/design.md, "Evaluation protocol"), from sampled desired and
measured EE poses: the one definition the env rollout (``envs.eval.report``) and the deploy loop (``deploy.sim_loop``) both report.

Over the valid steps k of a run (scored phase, before any fall), with poses in the task frame T:
    dr         mean |r_k - r_des,k|                  [m]
    dtheta     mean angle(q_k, q_des,k)               [deg]
    dr_dot     mean |v_k - v_des,k|                   [m/s]    v_k = (r_k - r_k-1) / dt
    dtheta_dot mean |w_k - w_des,k|                   [rad/s]  w_k = (q_k boxminus q_k-1) / dt
    ee_jerk    mean |j_k|                             [m/s^3]  j_k = (r_k - 3 r_k-1 + 3 r_k-2 - r_k-3) / dt^3
and the root mean squares of the same errors (``*_rmse``); ``dr_max`` the largest position error. The
velocities are scored from the second valid step on: the first one's difference reaches back before the
window; the jerk (the measured EE's smoothness, not an error: the commanded paths are piecewise linear) where
the four steps it reads are valid, None for a run with no such window. A run without a valid step has every
metric None.
"""

from __future__ import annotations

import math

from .arrays import NUMPY

def velocities(pos, quat, dt: float, ops=NUMPY):
    """Finite-difference linear and angular velocities (T, B, 3); the first step repeats the second."""
    v = (pos[1:] - pos[:-1]) / dt
    w = ops.lie.boxminus(quat[1:], quat[:-1]) / dt
    return ops.concat((v[:1], v)), ops.concat((w[:1], w))


def mean_rmse(err, valid, ops=NUMPY):
    """Mean and root mean square over the first axis of ``err`` where ``valid`` (0 where none is)."""
    count = ops.clamp_min(valid.sum(0), 1)
    err = ops.where(valid, err, 0.0)
    return err.sum(0) / count, ops.sqrt((err ** 2).sum(0) / count)


def jerk(pos, valid, dt: float, ops=NUMPY):
    """|j_k| (T, B) of the third backward difference of the positions and the (T, B) mask of the steps whose four
    samples k-3..k are valid (the first three steps are never)."""
    j = (pos[3:] - 3.0 * pos[2:-1] + 3.0 * pos[1:-2] - pos[:-3]) / dt ** 3
    window = valid[3:] & valid[2:-1] & valid[1:-2] & valid[:-3]
    return ops.concat((ops.zeros_like(pos[:3, :, 0]), ops.norm(j))), ops.concat((ops.zeros_like(valid[:3]), window))


def tracking_metrics(pos, quat, pos_des, quat_des, valid, dt: float, ops=NUMPY) -> list[dict[str, float | None]]:
    """One dict per run (column B) from (T, B, 3/4) samples and a (T, B) mask of the steps to score, computed
    with ``ops`` (``deploy.arrays``: numpy by default)."""
    v, w = velocities(pos, quat, dt, ops)
    v_des, w_des = velocities(pos_des, quat_des, dt, ops)
    first = valid & ~ops.concat((ops.zeros_like(valid[:1]), valid[:-1]))
    vel_valid = valid & ~first
    ee_jerk, jerk_valid = jerk(pos, valid, dt, ops)
    errors = {  # name -> (value per step, the steps it is scored at)
        "dr": (ops.norm(pos - pos_des), valid),
        "dtheta": (ops.lie.quat_angle(quat, quat_des) * (180.0 / math.pi), valid),
        "dr_dot": (ops.norm(v - v_des), vel_valid),
        "dtheta_dot": (ops.norm(w - w_des), vel_valid),
        "ee_jerk": (ee_jerk, jerk_valid),
    }
    out = [dict() for _ in range(pos.shape[1])]
    for name, (err, mask) in errors.items():
        mean, rmse = mean_rmse(err, mask, ops)
        counted = mask.any(0)
        for b in range(pos.shape[1]):
            value = (float(mean[b]), float(rmse[b])) if bool(counted[b]) or name != "ee_jerk" else (None, None)
            out[b][name], out[b][f"{name}_rmse"] = value
    dr_max = ops.amax(ops.where(valid, errors["dr"][0], 0.0))
    scored = valid.any(0)
    for b in range(pos.shape[1]):
        out[b]["dr_max"] = float(dr_max[b])
        if not bool(scored[b]):
            out[b] = {k: None for k in out[b]}
    return out
