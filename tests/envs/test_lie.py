"""envs.lie against scipy.spatial.transform and closed forms."""

import math

import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation, Slerp

from envs import lie


def T(x):
    return torch.tensor(x, dtype=torch.float64)

RNG = np.random.default_rng(0)
ROT = Rotation.random(64, random_state=1)
ROT2 = Rotation.random(64, random_state=2)


def wxyz(rot: Rotation) -> torch.Tensor:
    return torch.tensor(rot.as_quat(scalar_first=True))


def same_rotation(q1, q2, atol=1e-9):
    """q and -q are the same rotation."""
    err = torch.minimum((q1 - q2).abs().amax(-1), (q1 + q2).abs().amax(-1))
    assert err.max() < atol


def test_mul_apply_conj():
    q1, q2 = wxyz(ROT), wxyz(ROT2)
    same_rotation(lie.quat_mul(q1, q2), wxyz(ROT * ROT2))
    v = torch.tensor(RNG.normal(size=(64, 3)))
    torch.testing.assert_close(lie.quat_apply(q1, v), torch.tensor(ROT.apply(v.numpy())))
    torch.testing.assert_close(lie.quat_apply_inv(q1, v), torch.tensor(ROT.inv().apply(v.numpy())))


def test_exp_log_match_rotvec():
    w = torch.tensor(ROT.as_rotvec())
    same_rotation(lie.so3_exp(w), wxyz(ROT))
    torch.testing.assert_close(lie.so3_log(wxyz(ROT)), w)
    torch.testing.assert_close(lie.so3_log(-wxyz(ROT)), w)  # sign of q does not matter
    tiny = T([[1e-9, -2e-9, 3e-9], [0.0, 0.0, 0.0]])
    torch.testing.assert_close(lie.so3_log(lie.so3_exp(tiny)), tiny)


def test_closed_form_rotation_about_z():
    q = lie.so3_exp(T([0.0, 0.0, math.pi / 2]))
    torch.testing.assert_close(q, T([math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)]))
    torch.testing.assert_close(lie.quat_apply(q, T([1.0, 0, 0])), T([0.0, 1.0, 0.0]))


def test_boxplus_boxminus_inverse_and_global_frame():
    q1, q2 = wxyz(ROT), wxyz(ROT2)
    d = lie.boxminus(q1, q2)
    same_rotation(lie.boxplus(q2, d), q1)
    # global convention: the difference is the world-frame rotation vector of q1 q2^-1
    torch.testing.assert_close(d, torch.tensor((ROT * ROT2.inv()).as_rotvec()))


def test_slerp_matches_scipy():
    alphas = np.linspace(0, 1, 7)
    for i in range(8):
        pair = Rotation.concatenate([ROT[i], ROT2[i]])
        ref = Slerp([0, 1], pair)(alphas)
        q0, q1 = wxyz(ROT[i]).expand(7, 4), wxyz(ROT2[i]).expand(7, 4)
        same_rotation(lie.slerp(q0, q1, torch.tensor(alphas)), wxyz(ref))
    same_rotation(lie.slerp(wxyz(ROT), wxyz(ROT2), torch.zeros(64, dtype=torch.float64)), wxyz(ROT))
    same_rotation(lie.slerp(wxyz(ROT), wxyz(ROT2), torch.ones(64, dtype=torch.float64)), wxyz(ROT2))


def test_matrix_roundtrip():
    m = torch.tensor(ROT.as_matrix())
    torch.testing.assert_close(lie.matrix_from_quat(wxyz(ROT)), m)
    same_rotation(lie.quat_from_matrix(m), wxyz(ROT))
    # the branch for each of the four largest components
    for q in torch.eye(4, dtype=torch.float64):
        same_rotation(lie.quat_from_matrix(lie.matrix_from_quat(q)), q)


def test_yaw_roll_pitch():
    ypr = ROT.as_euler("ZYX")  # yaw, pitch, roll of R = Rz Ry Rx
    q = wxyz(ROT)
    torch.testing.assert_close(lie.roll_pitch(q), torch.tensor(ypr[:, [2, 1]]))
    same_rotation(lie.yaw_quat(q), wxyz(Rotation.from_euler("z", ypr[:, :1])))
    q_e = lie.quat_from_euler_xyz(*torch.tensor(ypr[:, [2, 1, 0]]).T)
    same_rotation(q_e, q)


def test_angle():
    q = lie.so3_exp(T([[0.0, 0.3, 0.0]]))
    assert lie.quat_angle(q, T([[1.0, 0, 0, 0]])).item() == pytest.approx(0.3)
