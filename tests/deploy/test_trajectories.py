"""Timed EE pose paths (deploy.trajectories.PosePath): files round-trip into the commands, slerp by hand,
pure rotations hold the position, bad files are clear errors."""

import math

import numpy as np
import pytest
import torch
import yaml

from deploy import se3
from deploy import trajectories as tr
from envs.eval.suites import APPROACH_S, SETTLE_S, Commander, Run

START = APPROACH_S + SETTLE_S


def about_z(angle):
    return [math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)]


def test_slerp_and_lerp_between_two_samples_by_hand():
    path = tr.PosePath("p", [0.0, 2.0], [[0.5, 0.0, 0.3], [0.5, 0.2, 0.3]], [about_z(0.0), about_z(math.pi / 2)])
    pos, quat = path.pose(np.array([1.0, 5.0]))
    np.testing.assert_allclose(pos, [[0.5, 0.1, 0.3], [0.5, 0.2, 0.3]], atol=1e-12)  # half way; held after the end
    np.testing.assert_allclose(quat[0], about_z(math.pi / 4), atol=1e-12)  # 45 deg about z
    np.testing.assert_allclose(quat[1], about_z(math.pi / 2), atol=1e-12)
    assert path.duration() == 2.0 and path.duration(2.0) == 1.0


def write_all_formats(tmp_path, times, xyz, quat):
    (tmp_path / "mine.yaml").write_text(yaml.safe_dump({"name": "mine", "frame": "task", "times": times,
                                                        "xyz": xyz, "quat": quat}))
    rows = [[t, *p, *q] for t, p, q in zip(times, xyz, quat)]
    (tmp_path / "mine.csv").write_text("t,x,y,z,qw,qx,qy,qz\n" + "\n".join(",".join(map(str, r)) for r in rows))
    np.savez(tmp_path / "mine.npz", times=times, xyz=xyz, quat=quat)
    return [tmp_path / f"mine.{ext}" for ext in ("yaml", "csv", "npz")]


def test_a_file_path_round_trips_into_the_commanded_poses(tmp_path):
    times = [0.0, 1.0, 2.5]
    xyz = [[0.6, -0.1, 0.3], [0.6, 0.0, 0.4], [0.55, 0.1, 0.35]]
    quat = [about_z(0.0), about_z(0.4), se3.quat_mul(about_z(0.4), [math.cos(0.2), math.sin(0.2), 0.0, 0.0]).tolist()]
    for file in write_all_formats(tmp_path, times, xyz, quat):
        path = tr.load_path(str(file))
        run = Run("path", "standing", 1.0, path, path.duration())
        commander = Commander([run, run], 0.02, torch.device("cpu"))
        commander.begin(torch.zeros(2, 3), torch.tensor([[1.0, 0, 0, 0]] * 2))
        for t, p, q in zip(times, xyz, quat):
            pos, qd = commander.desired(torch.full((2,), START + t))
            np.testing.assert_allclose(pos[0].numpy(), p, atol=1e-6)
            assert se3.quat_angle(qd[1].numpy().astype(np.float64), np.array(q)) < 1e-5


def test_pure_rotation_is_commanded_with_zero_linear_velocity():
    dt = 0.02
    for axis in range(3):
        path = tr.rotation(axis)
        run = Run("rotation", "standing", 1.0, path, path.duration())
        commander = Commander([run], dt, torch.device("cpu"))
        commander.begin(torch.zeros(1, 3), torch.tensor([[1.0, 0, 0, 0]]))
        steps = [commander.desired(torch.tensor([START + k * dt])) for k in range(int(path.duration() / dt) + 1)]
        pos = torch.stack([p[0] for p, _ in steps]).numpy()
        quat = torch.stack([q[0] for _, q in steps]).numpy().astype(np.float64)
        assert np.abs(np.diff(pos, axis=0)).max() < 1e-7  # zero linear velocity
        ref = se3.reference_orientation(np.array(tr.ROTATION_POINT))
        rel = np.stack([se3.so3_log(se3.quat_mul(q, se3.quat_conj(ref))) for q in quat])  # rotation in T
        peak = np.abs(rel).max(axis=0)[axis]  # +-45 deg about the axis, to within a sample step at 0.5 rad/s
        assert peak == pytest.approx(math.pi / 4, abs=tr.ROTATION_RATE * dt)
        assert np.abs(np.delete(rel, axis, axis=1)).max() < 1e-6  # about that axis only


def test_bad_path_files_are_clear_errors(tmp_path):
    (tmp_path / "short.yaml").write_text(yaml.safe_dump({"times": [0.0], "xyz": [[0, 0, 0]], "quat": [[1, 0, 0, 0]]}))
    with pytest.raises(ValueError, match=">= 2 samples"):
        tr.load_path(str(tmp_path / "short.yaml"))
    (tmp_path / "world.yaml").write_text(yaml.safe_dump({"frame": "world", "times": [0, 1], "xyz": [[0, 0, 0]] * 2,
                                                         "quat": [[1, 0, 0, 0]] * 2}))
    with pytest.raises(ValueError, match="frame 'world' is not supported"):
        tr.load_path(str(tmp_path / "world.yaml"))
    (tmp_path / "back.yaml").write_text(yaml.safe_dump({"times": [0, 2, 1], "xyz": [[0, 0, 0]] * 3,
                                                        "quat": [[1, 0, 0, 0]] * 3}))
    with pytest.raises(ValueError, match="rise strictly"):
        tr.load_path(str(tmp_path / "back.yaml"))
    with pytest.raises(ValueError, match="unknown path format"):
        tr.load_path(str(tmp_path / "path.txt"))
