"""Timed EE pose paths (deploy.trajectories.PosePath): files round-trip into the commands, slerp by hand,
pure rotations hold the position, bad files are clear errors."""

import math

import numpy as np
import pytest
import torch
import yaml

from deploy import se3
from deploy import trajectories as tr
from deploy.commander import Commander, Frames
from deploy.suites import APPROACH_S, SETTLE_S, Run
from envs.eval import TorchOps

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
        commander = Commander([run, run], TorchOps("cpu"))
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
        commander = Commander([run], TorchOps("cpu"))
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


class _Robot:
    """The two fields a world-frame command reads: the task frame's origin and heading in the world (1 env)."""

    def __init__(self, origin, yaw):
        self.task_origin_w = torch.tensor([origin], dtype=torch.float32)
        self.yaw_quat_w = torch.tensor([about_z(yaw)], dtype=torch.float32)


def _rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_world_frame_paths_load_and_stay_fixed_in_the_world(tmp_path):
    """A world-frame path is anchored at T where the robot stands for the first command of the scored phase
    (origin (0.2, 0.1, 0.5), heading 30 deg) and commanded in the current T: after the robot moved to
    (0.3, -0.1, 0.5) and turned to 120 deg, the point p = (0.6, 0, 0.3) of the path is at
    R_z(-120 deg) (o_a + R_z(30 deg) p - o) in T and its orientation is q_z(-90 deg) q."""
    (tmp_path / "w.yaml").write_text(yaml.safe_dump({"frame": "world", "times": [0.0, 1.0],
                                                     "xyz": [[0.6, 0.0, 0.3]] * 2, "quat": [[1, 0, 0, 0]] * 2}))
    (tmp_path / "w.csv").write_text("# frame: world\nt,x,y,z,qw,qx,qy,qz\n0,0.6,0,0.3,1,0,0,0\n1,0.6,0,0.3,1,0,0,0\n")
    paths = [tr.load_path(str(tmp_path / f)) for f in ("w.yaml", "w.csv")]
    assert [p.frame for p in paths] == ["world", "world"]
    np.savez(tmp_path / "t.npz", times=[0.0, 1.0], xyz=[[0.6, 0, 0.3]] * 2, quat=[[1, 0, 0, 0]] * 2)
    assert tr.load_path(str(tmp_path / "t.npz")).frame == "task"
    path, p = paths[0], np.array([0.6, 0.0, 0.3])
    o_a, yaw_a, o, yaw = np.array([0.2, 0.1, 0.5]), math.radians(30), np.array([0.3, -0.1, 0.5]), math.radians(120)
    expected = _rot_z(-yaw) @ (o_a + _rot_z(yaw_a) @ p - o)
    run = Run("path", "standing", 1.0, path, path.duration())
    commander = Commander([run], TorchOps("cpu"))
    commander.begin(torch.zeros(1, 3), torch.tensor([[1.0, 0, 0, 0]]))
    commander.desired(torch.tensor([START - 0.5]), _Robot(tuple(o), yaw))  # the approach: in T, no anchor
    assert not commander.anchored.any()
    first, _ = commander.desired(torch.tensor([START + 0.02]), _Robot(tuple(o_a), yaw_a))  # anchors here
    torch.testing.assert_close(first[0], torch.tensor(p, dtype=torch.float32), atol=1e-6, rtol=0)
    pos, quat = commander.desired(torch.tensor([START + 0.5]), _Robot(tuple(o), yaw))
    torch.testing.assert_close(pos[0], torch.tensor(expected, dtype=torch.float32), atol=1e-6, rtol=0)
    torch.testing.assert_close(quat[0], torch.tensor(about_z(yaw_a - yaw)), atol=1e-6, rtol=0)
    # the deployment loop: the same commander in numpy (float64), anchored the same way
    deployed = Commander([run])
    deployed.begin(np.zeros((1, 3)), np.array([[1.0, 0, 0, 0]]))
    frames = lambda origin, heading: Frames(np.array([about_z(heading)]), np.array([origin]))  # noqa: E731
    deployed.desired(np.array([START - 0.5]), frames(o, yaw))
    deployed.desired(np.array([START + 0.02]), frames(o_a, yaw_a))
    p_d, q_d = deployed.desired(np.array([START + 0.5]), frames(o, yaw))
    np.testing.assert_allclose(p_d[0], expected, atol=1e-9)
    np.testing.assert_allclose(q_d[0], about_z(yaw_a - yaw), atol=1e-9)


def test_bad_path_files_are_clear_errors(tmp_path):
    (tmp_path / "short.yaml").write_text(yaml.safe_dump({"times": [0.0], "xyz": [[0, 0, 0]], "quat": [[1, 0, 0, 0]]}))
    with pytest.raises(ValueError, match=">= 2 samples"):
        tr.load_path(str(tmp_path / "short.yaml"))
    (tmp_path / "base.yaml").write_text(yaml.safe_dump({"frame": "base", "times": [0, 1], "xyz": [[0, 0, 0]] * 2,
                                                        "quat": [[1, 0, 0, 0]] * 2}))
    with pytest.raises(ValueError, match="frame 'base' is not one of task, world"):
        tr.load_path(str(tmp_path / "base.yaml"))
    (tmp_path / "back.yaml").write_text(yaml.safe_dump({"times": [0, 2, 1], "xyz": [[0, 0, 0]] * 3,
                                                        "quat": [[1, 0, 0, 0]] * 3}))
    with pytest.raises(ValueError, match="rise strictly"):
        tr.load_path(str(tmp_path / "back.yaml"))
    (tmp_path / "path.txt").write_text("0 0 0")
    with pytest.raises(ValueError, match="unknown path format"):
        tr.load_path(str(tmp_path / "path.txt"))
    with pytest.raises(ValueError, match="missing.yaml: no such path file"):
        tr.load_path(str(tmp_path / "missing.yaml"))
    bad = {"nan.yaml": {"times": [0, 1], "xyz": [[0, 0, 0]] * 2, "quat": [[1, 0, 0, 0], [float("nan"), 0, 0, 0]]},
           "zero.yaml": {"times": [0, 1], "xyz": [[0, 0, 0]] * 2, "quat": [[1, 0, 0, 0], [0, 0, 0, 0]]},
           "list.yaml": [1, 2, 3]}
    for name, doc in bad.items():
        (tmp_path / name).write_text(yaml.safe_dump(doc))
    for name, message in (("nan.yaml", "quaternions of sample 1 is not finite"),
                          ("zero.yaml", "the quaternion of sample 1 is zero"), ("list.yaml", "is a mapping")):
        with pytest.raises(ValueError, match=f"{name}: .*{message}"):
            tr.load_path(str(tmp_path / name))
    (tmp_path / "broken.yaml").write_text("times: [0, 1\nxyz: ]")
    (tmp_path / "binary.csv").write_bytes(b"\xff\xfe\x00garbage")
    (tmp_path / "fake.npz").write_text("not a zip")
    for name in ("broken.yaml", "binary.csv", "fake.npz"):
        with pytest.raises(ValueError, match=f"{name}: "):
            tr.load_path(str(tmp_path / name))


def test_a_python_callable_path_samples_its_poses():
    """from_callable samples pose(t) at 50 Hz: a 1 s turn about z of T at a fixed point, exact at the samples."""
    path = tr.PosePath.from_callable("turn", lambda t: ((0.6, 0.0, 0.3), about_z(0.5 * t)), duration=1.0)
    assert len(path.times) == 51 and path.times[-1] == 1.0 and path.frame == "task"
    pos, quat = path.pose(np.array([0.0, 0.4, 1.0]))
    np.testing.assert_allclose(pos, [[0.6, 0.0, 0.3]] * 3)
    np.testing.assert_allclose(quat, [about_z(0.0), about_z(0.2), about_z(0.5)], atol=1e-12)
