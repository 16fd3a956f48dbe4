"""Evaluation paths have the paper's geometry and speed; metrics are exact on constructed traces."""

import math

import numpy as np
import pytest
import torch

from deploy import trajectories as tr
from envs import lie
from envs.eval import build_runs, tracking_metrics

DT = 0.02


def test_linear_paths_are_30_cm_along_each_axis():
    for axis in range(3):
        p = tr.linear(axis)
        assert p.length == pytest.approx(0.3, abs=1e-9)
        delta = p.at(0.3) - p.at(0.0)
        expected = np.zeros(3)
        expected[axis] = 0.3
        np.testing.assert_allclose(delta, expected, atol=1e-9)


def test_circle_radius_0_2_in_the_yz_plane():
    p = tr.circle()
    pts = p.at(np.linspace(0, p.length, 500))
    np.testing.assert_allclose(pts[:, 0], tr.CIRCLE_CENTER[0])  # a YZ plane in front of the robot
    r = np.linalg.norm(pts[:, 1:] - np.array(tr.CIRCLE_CENTER[1:]), axis=1)
    np.testing.assert_allclose(r, 0.2, atol=1e-6)
    assert p.length == pytest.approx(2 * math.pi * 0.2, rel=1e-5)
    np.testing.assert_allclose(p.at(0.0), p.at(p.length), atol=1e-9)  # one closed turn


def test_semicircle_radius_0_6_around_the_robot():
    p = tr.semicircle()
    pts = p.at(np.linspace(0, p.length, 300))
    np.testing.assert_allclose(np.linalg.norm(pts[:, :2], axis=1), 0.6, atol=1e-6)
    assert p.length == pytest.approx(math.pi * 0.6, rel=1e-5)
    assert pts[0, 1] == pytest.approx(-0.6) and pts[-1, 1] == pytest.approx(0.6) and (pts[:, 0] >= -1e-9).all()


def test_constant_speed_along_the_path():
    runs = [r for r in build_runs(["circle", "semicircle", "workspace_sweep"], ["standing"])]
    for run in runs:
        t = np.arange(0, run.duration, DT)
        pts = run.path.at(run.speed * t)
        step = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        # chords: v dt to 0.2%, except the few that cut a corner where the sweep's arcs and lines join
        close = np.isclose(step, run.speed * DT, rtol=2e-3)
        assert close.mean() > 0.99 and (step <= run.speed * DT * (1 + 2e-3)).all()


def test_workspace_sweep_covers_radii_and_heights():
    p = tr.workspace_sweep()
    pts = p.points
    radii = np.linalg.norm(pts[:, :2], axis=1)
    for r in tr.SWEEP_RADII:
        assert np.isclose(radii, r, atol=1e-3).sum() > 100
    assert set(np.round(pts[:, 2], 3)) >= set(tr.SWEEP_HEIGHTS)


def _trace(offset_pos=(0.0, 0.0, 0.0), offset_angle=0.0):
    t = torch.arange(100) * DT
    pos_des = torch.stack((0.5 + 0.1 * t, 0.2 * torch.sin(t), 0.3 + 0 * t), -1).unsqueeze(1)
    quat_des = lie.so3_exp(torch.stack((0 * t, 0.3 * t, 0.1 * t), -1)).unsqueeze(1)
    pos = pos_des + torch.tensor(offset_pos)
    quat = lie.quat_mul(lie.so3_exp(torch.tensor([0.0, 0.0, offset_angle])).expand_as(quat_des), quat_des)
    return pos, quat, pos_des, quat_des, torch.ones(100, 1, dtype=torch.bool)


def test_metrics_zero_for_perfect_tracking():
    m = tracking_metrics(*_trace(), DT)[0]
    for key in ("dr", "dtheta", "dr_dot", "dtheta_dot", "dr_rmse", "dtheta_rmse"):
        assert m[key] == pytest.approx(0.0, abs=1e-5), key


def test_metrics_equal_a_constant_offset():
    m = tracking_metrics(*_trace(offset_pos=(0.03, 0.0, -0.04), offset_angle=math.radians(5.0)), DT)[0]
    assert m["dr"] == pytest.approx(0.05, abs=1e-6) and m["dr_rmse"] == pytest.approx(0.05, abs=1e-6)
    assert m["dtheta"] == pytest.approx(5.0, abs=1e-3) and m["dr_max"] == pytest.approx(0.05, abs=1e-6)
    assert m["dr_dot"] == pytest.approx(0.0, abs=1e-4)  # a constant offset has the desired velocity


def test_unknown_suite_names_the_valid_ones():
    with pytest.raises(ValueError, match="chicken_head"):
        build_runs(["chiken_head"])


def test_rollout_keeps_the_task_gait_unless_a_run_names_one():
    import torch

    from envs.tasks import load_task
    from envs.env import LocoManipEnv
    from envs.eval import rollout

    traces = []

    def swing_after(runs):
        env = LocoManipEnv(load_task("anymal_d_arm_stand", [f"env.sim.num_envs={len(runs)}"]).env)
        traces.append(rollout(env, lambda obs: torch.zeros(len(runs), 18), runs, max_duration=0.1, progress=False))
        return env.commands.gait.swing_fraction

    standing = [r for r in build_runs(["linear"], ["standing"])][:1]
    assert standing[0].gait is None and swing_after(standing) == 0.0  # the stand task's stand gait
    assert swing_after(build_runs(["gait_transfer"])) == 0.5  # the trot the run commands
    # the trace keeps each step's schedule: the stand gait wants every foot down, the trot two (a diagonal pair)
    assert traces[0].contact_cmd.shape == (5, 1, 4) and traces[0].contact_cmd.all()
    assert (traces[1].contact_cmd.sum(dim=-1) == 2).all() and traces[1].contact.dtype == torch.bool


def test_a_fall_counts_only_while_its_run_lasts_and_a_divergence_is_a_fall():
    """Two runs batched together, 7 s of approach and settling + 0.1 s and + 0.3 s scored, 365 steps of 0.02 s.
    At step 358 (t = 7.18 s, after the short run's end at 7.1 s, before the long one's at 7.3 s) the env reports
    a termination of the short run's robot and a diverged simulation of the long run's; every other step
    neither (the env's own terminations masked, so only the rollout's bookkeeping is under test)."""
    import dataclasses

    from deploy import fall
    from envs.env import LocoManipEnv
    from envs.eval import rollout
    from envs.tasks import load_task
    from evaluation import EVAL_OVERRIDES

    base = build_runs(["linear"], ["standing"])[0]
    runs = [dataclasses.replace(base, duration=0.1), dataclasses.replace(base, duration=0.3)]
    evaluation = [*EVAL_OVERRIDES, "env.terrain.type=plane", *fall.env_overrides(), "env.sim.num_envs=2"]  # as make_env
    env = LocoManipEnv(load_task("anymal_d_arm_stand", evaluation).env)
    real_step, calls = env.step, []

    def step(actions):
        obs, reward, groups, _, time_out, info = real_step(actions)
        late = len(calls) == 358
        calls.append(late)
        info = {**info, "diverged": torch.tensor([False, late])}
        return obs, reward, groups, torch.tensor([late, False]), time_out, info

    env.step = step
    hold = lambda obs: (env.scene.default_joint_pos - env.robot.joint_pos) / env.action.scale  # stands 7.3 s
    trace = rollout(env, hold, runs, progress=False)
    assert len(calls) == 365 and trace.fell.tolist() == [False, True]
    assert trace.fell_in_approach.tolist() == [False, False]


def test_records_report_the_base_velocity_error_over_the_scored_steps():
    """vel_error = mean |v_cmd,xy - v_xy| over the scored steps only: commands 0.2 m/s along x; measured
    (0.1, 0.1) (error |(0.1, -0.1)| = sqrt(0.02): an L1 error would be 0.2, the largest component 0.1), (0.2, 0.05)
    (0.05), then a step outside the scored phase (0.0, 0.0) not counted."""
    from envs.eval.report import records
    from envs.eval.rollout import Trace

    run = build_runs(["linear"], ["walking"])[0]
    steps, z = 3, torch.zeros(3, 1, 3)
    quat = torch.tensor([1.0, 0, 0, 0]).expand(3, 1, 4)
    trace = Trace(runs=[run], dt=0.02, time=torch.arange(1, 4) * 0.02, pos=z, quat=quat, pos_des=z, quat_des=quat,
                  foot_height=torch.zeros(steps, 1, 4), swing_cmd=torch.zeros(steps, 1, 4), base_vel=torch.tensor([[[0.1, 0.1, 0]], [[0.2, 0.05, 0]], [[0.0, 0, 0]]]),
                  base_cmd=torch.tensor([[0.2, 0.0, 0.0]]).expand(3, 1, 3), height=torch.full((3, 1), 0.5),
                  scored=torch.tensor([[True], [True], [False]]), fell=torch.tensor([False]),
                  fell_in_approach=torch.tensor([False]))
    (rec,) = records(trace)
    assert rec["vel_error"] == pytest.approx((math.sqrt(0.02) + 0.05) / 2) and rec["dr"] == pytest.approx(0.0)


def test_runs_are_batched_by_similar_duration():
    """Totals 48.5, 32.1, 19.6, 13.3, 13.0 and 10.0 s with ratio 0.75: 32.1 < 0.75 x 48.5 = 36.4, 19.6 < 24.1 and
    13.3 < 14.7 each open a batch; 13.0 and 10.0 >= 0.75 x 13.3 = 9.98 join the last one (equal runs in order)."""
    from envs.eval import duration_batches
    from deploy.suites import APPROACH_S, SETTLE_S, Run

    def run(total, start=0):
        return Run("linear", "standing", 0.1, None, total - APPROACH_S - SETTLE_S, start=start)

    runs = [run(10.0), run(13.0), run(13.3), run(48.5, 0), run(48.5, 1), run(19.6), run(32.1)]
    batches = duration_batches(runs)
    assert [[round(r.total_duration, 1) for r in b] for b in batches] == [[48.5, 48.5], [32.1], [19.6],
                                                                         [13.3, 13.0, 10.0]]
    assert [r.start for r in batches[0]] == [0, 1]
    assert duration_batches(runs, ratio=0.0) == [sorted(runs, key=lambda r: -r.total_duration)]


def test_contact_match_is_the_share_of_scored_steps_on_the_schedule():
    """Six steps, the first and last not scored. Foot 0: contact 1 0 0 1 against the schedule 1 0 1 1 -> 3 of 4
    (over all six steps 4 of 6); foot 1 never lifts, the schedule wants it up twice -> 2 of 4."""
    from envs.eval.report import contact_match

    contact = torch.tensor([[1, 1], [1, 1], [0, 1], [0, 1], [1, 1], [1, 1]], dtype=torch.bool)
    cmd = torch.tensor([[1, 1], [1, 0], [0, 0], [1, 1], [1, 1], [0, 1]], dtype=torch.bool)
    scored = torch.tensor([False, True, True, True, True, False])
    assert contact_match(contact, cmd, scored) == pytest.approx([0.75, 0.5])


def test_swing_peak_ratios_count_complete_swings_only():
    from envs.eval.report import swing_peak_ratios

    # 10 scored steps of 12, two feet. Foot 0: swings at steps 2-3 (cmd peak 0.08, measured peak 0.06) and 6-8
    # (cmd peak 0.08, measured 0.04): ratios 0.75 and 0.5, mean 0.625. Foot 1: a swing from step 0 (cut by the
    # window's start, left out), one at 5 (cmd 0.04, measured 0.05: 1.25) and one at 9-10 that the window's end
    # cuts (left out; counted, foot 1 would give (1.25 + 0.02 / 0.04) / 2 = 0.875, or with its unscored step
    # (1.25 + 0.9 / 0.04) / 2 = 11.875).
    cmd = np.zeros((12, 2))
    cmd[2:4, 0], cmd[6:9, 0] = [0.05, 0.08], [0.03, 0.08, 0.02]
    cmd[0:2, 1], cmd[5, 1], cmd[9:11, 1] = [0.08, 0.04], 0.04, 0.04
    height = np.zeros((12, 2))
    height[2:4, 0], height[6:9, 0] = [0.06, 0.01], [0.02, 0.04, 0.0]
    height[0:2, 1], height[5, 1], height[9:11, 1] = [0.3, 0.3], 0.05, [0.02, 0.9]
    scored = np.array([True] * 10 + [False] * 2)
    assert swing_peak_ratios(height, cmd, scored) == pytest.approx([0.625, 1.25])
    assert swing_peak_ratios(height, np.zeros((12, 2)), scored) == [None, None]  # standing: no swing
