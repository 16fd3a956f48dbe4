"""Quaternions and SO(3) in numpy, for the torch-free deployment side.

The same conventions as ``envs.lie`` (w, x, y, z; global boxplus / boxminus: q boxplus w = Exp(w) q,
q1 boxminus q2 = Log(q1 q2^-1)); ``tests/deploy`` checks both agree. Inputs are (..., 4) / (..., 3).
"""

from __future__ import annotations

import numpy as np


def normalize(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9)


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack((w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2), axis=-1)


def quat_conj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_apply(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def quat_apply_inv(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    return quat_apply(quat_conj(q), v)


def quat_canonical(q: np.ndarray) -> np.ndarray:
    return np.where(q[..., :1] < 0, -q, q)


def so3_exp(w: np.ndarray) -> np.ndarray:
    angle = np.linalg.norm(w, axis=-1, keepdims=True)
    scale = np.where(angle < 1e-6, 0.5 - angle**2 / 48.0, np.sin(0.5 * angle) / np.maximum(angle, 1e-12))
    return np.concatenate((np.cos(0.5 * angle), w * scale), axis=-1)


def so3_log(q: np.ndarray) -> np.ndarray:
    q = quat_canonical(q)
    u = q[..., 1:]
    s = np.linalg.norm(u, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(s, q[..., :1])
    scale = np.where(s < 1e-6, 2.0 / np.maximum(q[..., :1], 1e-12), angle / np.maximum(s, 1e-12))
    return u * scale


def boxminus(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    return so3_log(quat_mul(q1, quat_conj(q2)))


def slerp(q0: np.ndarray, q1: np.ndarray, alpha) -> np.ndarray:
    return quat_mul(so3_exp(np.asarray(alpha)[..., None] * boxminus(q1, q0)), q0)


def roll_pitch(q: np.ndarray) -> np.ndarray:
    """Roll and pitch [rad] (..., 2) of the ZYX Euler decomposition q = Rz(yaw) Ry(pitch) Rx(roll)."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=np.float64), -1, 0)
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    return np.stack((roll, pitch), axis=-1)


def yaw_quat(q: np.ndarray) -> np.ndarray:
    w, x, y, z = np.moveaxis(q, -1, 0)
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    zero = np.zeros_like(yaw)
    return np.stack((np.cos(0.5 * yaw), zero, zero, np.sin(0.5 * yaw)), axis=-1)


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """(..., 4) -> (..., 3, 3) rotation matrices of (normalised) quaternions."""
    w, x, y, z = np.moveaxis(normalize(np.asarray(q, dtype=np.float64)), -1, 0)
    rows = ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def quat_from_matrix(m: np.ndarray) -> np.ndarray:
    """(3, 3) -> (4,), w >= 0 (MuJoCo's conversion, canonicalised)."""
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(m, dtype=np.float64).reshape(9))
    return quat_canonical(q)


def quat_angle(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    return np.linalg.norm(boxminus(q1, q2), axis=-1)


def reference_orientation(goal: np.ndarray) -> np.ndarray:
    """Frame with z along the torso -> goal vector (the T origin) and x along gravity (down)."""
    z = normalize(goal)
    down, forward = np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0])
    x = down - (z @ down) * z
    if np.linalg.norm(x) < 1e-3:
        x = forward - (z @ forward) * z
    x = normalize(x)
    return quat_from_matrix(np.stack((x, np.cross(z, x), z), axis=1))
