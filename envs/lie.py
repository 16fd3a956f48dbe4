"""Quaternions and the Lie group SO(3), batched in torch (docs/design.md, "Frames").

Conventions:
  * quaternions are (w, x, y, z), Hamilton product, active rotations: ``quat_apply(q, v) = R(q) v``;
  * rotation vectors (axis * angle) are the SO(3) tangent space, with ``so3_exp`` / ``so3_log``;
  * boxplus / boxminus use the GLOBAL (left) perturbation, so differences are angular displacements in the
    frame the orientations are expressed in:
        q boxplus w    = Exp(w) * q
        q1 boxminus q2 = Log(q1 * q2^-1)          so that  q2 boxplus (q1 boxminus q2) = q1
    With orientations expressed in the task frame, ``(q_target boxminus q) / dt`` is the task-frame angular
    velocity that rotates q onto q_target in dt;
  * ``slerp(q0, q1, a) = q0 boxplus a (q1 boxminus q0)``, the shortest arc.
All functions take (..., 4) / (..., 3) tensors and broadcast over leading dimensions.
"""

from __future__ import annotations

import torch

_EPS = 1e-9


def normalize(v: torch.Tensor, eps: float = _EPS) -> torch.Tensor:
    """v / |v| along the last axis."""
    return v / v.norm(dim=-1, keepdim=True).clamp_min(eps)


def quat_mul(q1: torch.Tensor, q2: torch.Tensor) -> torch.Tensor:
    """Hamilton product q1 * q2 (rotate by q2, then by q1)."""
    w1, x1, y1, z1 = q1.unbind(-1)
    w2, x2, y2, z2 = q2.unbind(-1)
    return torch.stack(
        (
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ),
        dim=-1,
    )


def quat_conj(q: torch.Tensor) -> torch.Tensor:
    """Conjugate = inverse of a unit quaternion."""
    return q * q.new_tensor([1.0, -1.0, -1.0, -1.0])


def quat_apply(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """R(q) v, via v' = v + 2 w (u x v) + 2 u x (u x v) with q = (w, u)."""
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * torch.cross(u, v, dim=-1)
    return v + w * t + torch.cross(u, t, dim=-1)


def quat_apply_inv(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """R(q)^T v."""
    return quat_apply(quat_conj(q), v)


def quat_canonical(q: torch.Tensor) -> torch.Tensor:
    """The representative with w >= 0 (q and -q are the same rotation)."""
    return torch.where(q[..., :1] < 0, -q, q)


def so3_exp(w: torch.Tensor) -> torch.Tensor:
    """Rotation vector -> unit quaternion: (cos(|w|/2), sin(|w|/2) w/|w|)."""
    angle = w.norm(dim=-1, keepdim=True)
    half = 0.5 * angle
    # sin(half)/angle -> 1/2 - angle^2/48 as angle -> 0
    small = angle < 1e-6
    scale = torch.where(small, 0.5 - angle * angle / 48.0, torch.sin(half) / angle.clamp_min(1e-12))
    return torch.cat((torch.cos(half), w * scale), dim=-1)


def so3_log(q: torch.Tensor) -> torch.Tensor:
    """Unit quaternion -> rotation vector with angle in [0, pi] (shortest rotation)."""
    q = quat_canonical(q)
    u = q[..., 1:]
    s = u.norm(dim=-1, keepdim=True)
    angle = 2.0 * torch.atan2(s, q[..., :1])
    # angle/s -> 2/w (1 + s^2/(3w^2)) as s -> 0
    small = s < 1e-6
    scale = torch.where(small, 2.0 / q[..., :1].clamp_min(1e-12), angle / s.clamp_min(1e-12))
    return u * scale


def boxplus(q: torch.Tensor, w: torch.Tensor) -> torch.Tensor:
    """q boxplus w = Exp(w) * q (w in the frame q is expressed in)."""
    return quat_mul(so3_exp(w), q)


def boxminus(q1: torch.Tensor, q2: torch.Tensor) -> torch.Tensor:
    """q1 boxminus q2 = Log(q1 * q2^-1): the rotation vector taking q2 to q1."""
    return so3_log(quat_mul(q1, quat_conj(q2)))


def slerp(q0: torch.Tensor, q1: torch.Tensor, alpha: torch.Tensor) -> torch.Tensor:
    """q0 boxplus alpha (q1 boxminus q0); alpha (...,) or (..., 1) in [0, 1]."""
    if alpha.dim() == q0.dim() - 1:
        alpha = alpha.unsqueeze(-1)
    return boxplus(q0, alpha * boxminus(q1, q0))


def quat_angle(q1: torch.Tensor, q2: torch.Tensor) -> torch.Tensor:
    """Angle [rad] of the rotation between two orientations, in [0, pi]."""
    return boxminus(q1, q2).norm(dim=-1)


def quat_from_matrix(m: torch.Tensor) -> torch.Tensor:
    """Rotation matrices (..., 3, 3) -> unit quaternions (w >= 0), Shepperd's method (branch-free)."""
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    # the four candidates 4 w^2, 4 x^2, 4 y^2, 4 z^2; use the largest for numerical stability
    cands = torch.stack(
        (
            torch.stack((1 + m00 + m11 + m22, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                         m[..., 1, 0] - m[..., 0, 1]), dim=-1),
            torch.stack((m[..., 2, 1] - m[..., 1, 2], 1 + m00 - m11 - m22, m[..., 0, 1] + m[..., 1, 0],
                         m[..., 0, 2] + m[..., 2, 0]), dim=-1),
            torch.stack((m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0], 1 - m00 + m11 - m22,
                         m[..., 1, 2] + m[..., 2, 1]), dim=-1),
            torch.stack((m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1],
                         1 - m00 - m11 + m22), dim=-1),
        ),
        dim=-2,
    )  # (..., 4 candidates, 4)
    diag = torch.stack((1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22), -1)
    best = diag.argmax(dim=-1, keepdim=True)
    q = torch.gather(cands, -2, best.unsqueeze(-1).expand(*best.shape[:-1], 1, 4)).squeeze(-2)
    return quat_canonical(normalize(q))


def matrix_from_quat(q: torch.Tensor) -> torch.Tensor:
    """Unit quaternions -> rotation matrices (..., 3, 3)."""
    w, x, y, z = q.unbind(-1)
    return torch.stack(
        (
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        ),
        dim=-1,
    ).reshape(*q.shape[:-1], 3, 3)


def quat_from_axis_angle(axis: torch.Tensor, angle: torch.Tensor) -> torch.Tensor:
    """Rotation of ``angle`` (...,) about the unit ``axis`` (..., 3)."""
    return so3_exp(axis * angle.unsqueeze(-1))


def yaw_quat(q: torch.Tensor) -> torch.Tensor:
    """The yaw-only part of q: rotation about world z with q's heading (its x axis projected on xy)."""
    w, x, y, z = q.unbind(-1)
    yaw = torch.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    half = 0.5 * yaw
    zero = torch.zeros_like(yaw)
    return torch.stack((torch.cos(half), zero, zero, torch.sin(half)), dim=-1)


def roll_pitch(q: torch.Tensor) -> torch.Tensor:
    """Roll and pitch [rad] (..., 2) of the ZYX Euler decomposition q = Rz(yaw) Ry(pitch) Rx(roll)."""
    w, x, y, z = q.unbind(-1)
    roll = torch.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = torch.asin((2 * (w * y - z * x)).clamp(-1.0, 1.0))
    return torch.stack((roll, pitch), dim=-1)


def quat_from_euler_xyz(roll: torch.Tensor, pitch: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
    """q = Rz(yaw) Ry(pitch) Rx(roll)."""
    ones = torch.ones_like(roll)
    zeros = torch.zeros_like(roll)
    qx = quat_from_axis_angle(torch.stack((ones, zeros, zeros), -1), roll)
    qy = quat_from_axis_angle(torch.stack((zeros, ones, zeros), -1), pitch)
    qz = quat_from_axis_angle(torch.stack((zeros, zeros, ones), -1), yaw)
    return quat_mul(qz, quat_mul(qy, qx))
