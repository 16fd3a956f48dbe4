"""The tracking metrics' one definition (deploy.metrics): exact on a constructed trajectory, and the same
numbers from the env rollout's records (torch) and the deploy loop's (numpy) for the same trajectory."""

import math

import numpy as np
import pytest
import torch

from deploy import se3
from deploy.metrics import tracking_metrics
from deploy.sim_loop import record_metrics
from deploy.suites import build_runs
from envs.eval.report import records
from envs.eval.rollout import Trace

DT = 0.1


def about_z(angles) -> np.ndarray:
    return np.stack([[math.cos(a / 2), 0.0, 0.0, math.sin(a / 2)] for a in angles])


def constructed():
    """5 steps, the middle three scored. Desired: 1 m/s along x, identity orientation. Measured: offset along
    z by 0.5 (not scored), 0.03, 0.04, 0.04, then 1.0 (not scored); turned about z by 0.5 (not scored), 0.1,
    0.2, 0.2, 1.0 (not scored) rad."""
    k = np.arange(5)
    pos_des = np.stack((DT * k, 0 * k, 0 * k), -1).astype(float)
    pos = pos_des + np.array([[0, 0, 0.5], [0, 0, 0.03], [0, 0, 0.04], [0, 0, 0.04], [0, 0, 1.0]])
    quat_des = about_z([0.0] * 5)
    quat = about_z([0.5, 0.1, 0.2, 0.2, 1.0])
    scored = np.array([False, True, True, True, False])
    return pos, quat, pos_des, quat_des, scored


def test_metrics_of_a_constructed_trajectory_by_hand():
    """Position errors over the scored steps 0.03, 0.04, 0.04 m: mean 0.11 / 3, rms sqrt(0.0041 / 3), max 0.04.
    Velocity errors from the second scored step on (the first one's difference, (0.03 - 0.5) / 0.1 m/s, reaches
    back before the window): (0.04 - 0.03) / 0.1 = 0.1 and 0 m/s: mean 0.05, rms sqrt(0.01 / 2). Angles 0.1,
    0.2, 0.2 rad: mean 0.5 / 3 rad; angular velocity errors 1.0 and 0 rad/s: mean 0.5, rms sqrt(1 / 2)."""
    pos, quat, pos_des, quat_des, scored = constructed()
    (m,) = tracking_metrics(pos[:, None], quat[:, None], pos_des[:, None], quat_des[:, None], scored[:, None], DT)
    expected = {"dr": 0.11 / 3, "dr_rmse": math.sqrt(0.0041 / 3), "dr_max": 0.04,
                "dtheta": math.degrees(0.5 / 3), "dtheta_rmse": math.degrees(math.sqrt(0.09 / 3)),
                "dr_dot": 0.05, "dr_dot_rmse": math.sqrt(0.01 / 2), "dtheta_dot": 0.5, "dtheta_dot_rmse": math.sqrt(0.5)}
    assert m.pop("ee_jerk") is None and m.pop("ee_jerk_rmse") is None  # three scored steps: no jerk window
    assert m == pytest.approx(expected, rel=1e-9, abs=1e-12)


def test_jerk_of_a_cubic_and_of_one_displaced_sample():
    """x = a t^3 has the jerk 6a everywhere, and a backward third difference is exact on a cubic. One sample
    displaced by d at step 5 of 10 (the rest at rest) enters the windows ending at steps 5..8 with the weights
    1, -3, 3, -1: |j| = (1, 3, 3, 1) d / dt^3 there, 0 at steps 3, 4, 9 -> mean 8 d / (7 dt^3) over the seven
    windows, rms sqrt(20 / 7) d / dt^3; with step 9 unscored, six windows: mean 8 d / (6 dt^3)."""
    t = np.arange(10) * DT
    cubic = np.stack((2.0 * t ** 3, 0 * t, 0 * t), -1)
    bump = np.zeros((10, 3))
    bump[5, 1] = 0.01
    pos = np.stack((cubic, bump, bump), 1)
    quat = np.tile(about_z([0.0]), (10, 3, 1))
    valid = np.ones((10, 3), dtype=bool)
    valid[9, 2] = False
    smooth, once, cut = tracking_metrics(pos, quat, pos, quat, valid, DT)
    assert smooth["ee_jerk"] == pytest.approx(12.0, rel=1e-9) and smooth["ee_jerk_rmse"] == pytest.approx(12.0, rel=1e-9)
    scale = 0.01 / DT ** 3
    assert once["ee_jerk"] == pytest.approx(8 / 7 * scale) and once["ee_jerk_rmse"] == pytest.approx(math.sqrt(20 / 7) * scale)
    assert cut["ee_jerk"] == pytest.approx(8 / 6 * scale)


def test_a_run_without_a_scored_step_has_no_metrics():
    pos, quat, pos_des, quat_des, scored = constructed()
    scored = np.stack((scored, np.zeros(5, dtype=bool)), 1)
    two = lambda x: np.stack((x, x), 1)  # noqa: E731
    scored_run, unscored = tracking_metrics(two(pos), two(quat), two(pos_des), two(quat_des), scored, DT)
    assert scored_run["dr_max"] == pytest.approx(0.04) and set(unscored.values()) == {None}


def wavy(steps: int = 60):
    """A trajectory with position and orientation errors that vary in time, its first and last steps unscored."""
    t = np.arange(steps) * 0.02
    pos_des = np.stack((0.5 + 0.05 * t, 0.1 * np.sin(t), 0.3 + 0 * t), -1)
    pos = pos_des + 0.01 * np.stack((np.sin(7 * t), np.cos(5 * t), np.sin(3 * t)), -1)
    quat_des = np.stack([se3.so3_exp(np.array([0.0, 0.3 * x, 0.1 * x])) for x in t])
    quat = np.stack([se3.quat_mul(se3.so3_exp(np.array([0.05 * math.sin(9 * x), 0.0, 0.02])), q)
                     for x, q in zip(t, quat_des)])
    height = 0.5 + 0.01 * np.cos(t)
    scored = (t > 0.1) & (t < t[-1] - 0.1)
    return pos, quat, pos_des, quat_des, height, scored


def env_record(pos, quat, pos_des, quat_des, height, scored, dtype):
    """The env rollout's record (envs.eval.report.records) of one run with these samples."""
    tensor = lambda x: torch.as_tensor(np.asarray(x)[:, None], dtype=dtype)  # noqa: E731
    steps = len(pos)
    trace = Trace(runs=build_runs(["linear"], ["standing"])[:1], dt=0.02, time=torch.arange(1, steps + 1) * 0.02,
                  pos=tensor(pos), quat=tensor(quat), pos_des=tensor(pos_des), quat_des=tensor(quat_des),
                  foot_height=torch.zeros(steps, 1, 4), swing_cmd=torch.zeros(steps, 1, 4), base_vel=torch.zeros(steps, 1, 3),
                  base_cmd=torch.zeros(steps, 1, 3), height=tensor(height), scored=torch.as_tensor(scored)[:, None],
                  fell=torch.tensor([False]), fell_in_approach=torch.tensor([False]))
    return records(trace)[0]


def test_the_env_rollout_and_the_deploy_loop_report_the_same_numbers():
    """One trajectory through both records: the same numbers (in float64 to rounding; the env's float32
    tensors to float32 rounding), dr_max included. The jerk's third difference of float32 positions of ~0.6 m
    cancels: its rounding is up to 8 eps |r| / dt^3 = 8 x 6e-8 x 0.6 / 0.02^3 = 0.036 m/s^3."""
    samples = wavy()
    deployed = record_metrics(*samples, dt=0.02)
    assert set(deployed) >= {"dr", "dtheta", "dr_dot", "dtheta_dot", "dr_rmse", "dtheta_rmse", "dr_dot_rmse",
                             "dtheta_dot_rmse", "dr_max", "height_mean", "height_min"}
    assert deployed["dr"] > 0.005 and deployed["dtheta_dot"] > 0.1  # errors worth comparing
    for dtype, rel in ((torch.float64, 1e-12), (torch.float32, 1e-4)):
        env = env_record(*samples, dtype=dtype)
        jerk = {k: deployed.pop(k) for k in ("ee_jerk", "ee_jerk_rmse")}
        assert {k: env[k] for k in deployed} == pytest.approx(deployed, rel=rel), dtype
        assert {k: env[k] for k in jerk} == pytest.approx(jerk, rel=rel, abs=0.0 if dtype == torch.float64 else 0.036)
        deployed.update(jerk)
