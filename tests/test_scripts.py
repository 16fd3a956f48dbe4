"""The scripts in scripts/: plot_runs turns TensorBoard logs into curves, ship_checkpoint, diagnose_policy,
reachability, reward_audit."""

import os
import sys

import pytest

from ppo_fixtures import zero_last_layer
from torch.utils.tensorboard import SummaryWriter

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
import diagnose_policy  # noqa: E402
import plot_runs  # noqa: E402
import reachability  # noqa: E402
import reward_audit  # noqa: E402
import ship_checkpoint  # noqa: E402


def test_plot_runs_reads_event_files(tmp_path):
    runs = []
    for name, slope in (("2026-12-13_10-00-00_multi", 0.01), ("2026-12-13_10-00-01_single", 0.02)):
        run = tmp_path / name
        writer = SummaryWriter(str(run))
        for it in range(30):
            writer.add_scalar("metrics/ee_pos_error", 0.5 - slope * it, it)
            writer.add_scalar("metrics/base_vel_error", 0.2, it)
        writer.close()
        runs.append(str(run))
    data = plot_runs.load(runs[0], plot_runs.DEFAULT_TAGS)
    assert len(data["metrics/ee_pos_error"][0]) == 30
    assert abs(data["metrics/ee_pos_error"][1][-1] - (0.5 - 0.01 * 29)) < 1e-6
    assert plot_runs.label(runs[1]) == "single"
    out = tmp_path / "ablation.png"
    plot_runs.main([*runs, "--out", str(out), "--smooth", "5", "--max-iteration", "19"])
    assert out.stat().st_size > 1000


def test_plot_runs_keeps_the_latest_value_of_a_resumed_iteration(tmp_path, capsys):
    import time

    run = tmp_path / "2026-12-13_10-00-00_resumed"
    for value in (1.0, 2.0):  # the first process logged iterations 0..9, the resumed one 5..9 again
        writer = SummaryWriter(str(run), filename_suffix=f".{value}")
        for it in range(0 if value == 1.0 else 5, 10):
            writer.add_scalar("metrics/ee_pos_error", value, it)
        writer.close()
        time.sleep(0.01)
    steps, values = plot_runs.load(str(run), ["metrics/ee_pos_error"])["metrics/ee_pos_error"]
    assert steps.tolist() == list(range(10)) and values.tolist() == [1.0] * 5 + [2.0] * 5
    plot_runs.main([str(run), "--tags", "metrics/ee_pos_error", "--out", str(tmp_path / "r.png"), "--smooth", "2",
                    "--max-iteration", "4"])
    assert "last 2 its (to 4): 1.0000" in capsys.readouterr().out


def test_plot_runs_against_wall_time_cuts_at_equal_minutes(tmp_path, capsys):
    # a fast run (6 s per iteration) and a slow one (12 s): at 1.0 min the fast one has done 10 iterations, the
    # slow one 5; the error falls by 0.01 per iteration in both
    runs = []
    for name, seconds in (("2026-12-13_10-00-00_fast", 6.0), ("2026-12-13_10-00-01_slow", 12.0)):
        run = tmp_path / name
        writer = SummaryWriter(str(run))
        for it in range(20):
            writer.add_scalar("metrics/ee_pos_error", 1.0 - 0.01 * it, it)
            writer.add_scalar("Performance/collection_time", seconds / 2, it)
            writer.add_scalar("Performance/learning_time", seconds / 2, it)
        writer.close()
        runs.append(str(run))
    assert plot_runs.wall_minutes(runs[1])[4] == 1.0  # 5 iterations x 12 s
    logged = tmp_path / "2026-12-13_10-00-03_logged"  # the runner's own wall time wins over the sum
    writer = SummaryWriter(str(logged))
    for it in range(3):
        writer.add_scalar("Perf/training_wall_min", 0.5 * (it + 1), it)
        writer.add_scalar("Performance/collection_time", 1.0, it)
        writer.add_scalar("Performance/learning_time", 1.0, it)
    writer.close()
    assert plot_runs.wall_minutes(str(logged)) == {0: 0.5, 1: 1.0, 2: 1.5}
    plot_runs.main([*runs, "--tags", "metrics/ee_pos_error", "--out", str(tmp_path / "w.png"), "--smooth", "1",
                    "--max-minutes", "1.0"])
    out = capsys.readouterr().out
    assert "fast" in out and "(to 1.0 min): 0.9100" in out  # iteration 9: 1 - 0.09
    assert "(to 1.0 min): 0.9600" in out  # the slow run's iteration 4
    bare = tmp_path / "2026-12-13_10-00-02_bare"
    writer = SummaryWriter(str(bare))
    writer.add_scalar("metrics/ee_pos_error", 1.0, 0)
    writer.close()
    with pytest.raises(ValueError, match="cannot plot against wall time"):
        plot_runs.main([str(bare), "--x", "wall", "--out", str(tmp_path / "b.png")])


def random_run(path, name: str = "model_7.pt", task: str = "anymal_d_arm_stand", zero_actions: bool = False):
    """A run folder with a randomly initialised policy of ``task`` (small networks) and its config; with
    ``zero_actions`` its actions are 0 (its last layer zeroed)."""
    import envs
    from envs.tasks import load_task
    from multicritic_ppo import Runner, to_rsl_rl
    from multicritic_ppo.runs import write_config

    cfg = load_task(task, ["env.sim.num_envs=2", "train.actor.hidden_dims=[32, 32]",
                           "train.critic.hidden_dims=[32, 32]"])
    runner = Runner(envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env)), to_rsl_rl(cfg.train), log_dir=None,
                    meta={"task": task, "mode": "rl"})
    if zero_actions:
        zero_last_layer(runner.alg.get_policy())
    path.mkdir()
    runner.save(str(path / name))
    write_config(str(path), cfg)
    return path


def test_ship_checkpoint_drops_the_optimizer_and_exports(tmp_path):
    import torch

    import play

    run, dest = random_run(tmp_path / "run"), tmp_path / "shipped"
    later = torch.load(run / "model_7.pt", weights_only=True)
    torch.save({**later, "iter": 9, "iterations": 10}, run / "model_9.pt")  # the run's latest; a checkpoint given by name wins
    ship_checkpoint.main([str(run / "model_7.pt"), str(dest)])
    full, small = torch.load(run / "model_7.pt", weights_only=True), torch.load(dest / "model.pt", weights_only=True)
    assert any("optimizer" in k for k in full) and not any("optimizer" in k for k in small)
    assert small["iterations"] == full["iterations"] == 0 and small["iter"] is None
    for key in ("actor_state_dict", "critic_state_dict"):
        for name, tensor in full[key].items():
            assert torch.equal(small[key][name], tensor)
    assert (dest / "exports" / "policy.onnx").exists() and (dest / "exports" / "policy.pt").exists()
    assert (dest / "config.yaml").exists()
    play.main(["--checkpoint", str(dest / "model.pt"), "--eval", "linear", "--max-duration", "7.1", "--out",
               str(tmp_path / "eval"), "--no-progress"])  # a shipped checkpoint evaluates without its optimizer
    assert (tmp_path / "eval" / "metrics.json").exists()


def tree(folder) -> dict[str, bytes]:
    """Every file under ``folder`` (relative path -> bytes)."""
    return {os.path.relpath(os.path.join(root, f), folder): open(os.path.join(root, f), "rb").read()
            for root, _, files in os.walk(folder) for f in files}


def test_shipping_onto_a_folder_needs_force_and_keeps_the_old_one(tmp_path, capsys):
    """An empty DEST is simply filled; one with files is refused without --force and left as it was; with it, DEST
    holds exactly the new shipment and the old folder, byte for byte, is kept as DEST.replaced-<timestamp>."""
    import torch

    from multicritic_ppo.runner import read_checkpoint

    run, dest = random_run(tmp_path / "run"), tmp_path / "shipped"
    dest.mkdir()
    ship_checkpoint.main([str(run), str(dest)])
    (dest / "run").mkdir()
    (dest / "run" / "notes.txt").write_text("kept with the old shipment\n")
    before = tree(dest)
    with pytest.raises(SystemExit, match=f"error: {dest} exists .*pass --force"):
        ship_checkpoint.main([str(run), str(dest)])
    assert tree(dest) == before and sorted(os.listdir(tmp_path)) == ["run", "shipped"]
    torch.save({**read_checkpoint(str(run / "model_7.pt")), "iter": 9, "iterations": 10}, run / "model_9.pt")
    ship_checkpoint.main([str(run), str(dest), "--force"])
    (old,) = [p for p in tmp_path.iterdir() if p.name.startswith("shipped.replaced-")]
    assert tree(old) == before and sorted(os.listdir(tmp_path)) == sorted(["run", "shipped", old.name])
    assert sorted(os.listdir(dest)) == ["config.yaml", "exports", "model.pt"]
    assert read_checkpoint(str(dest / "model.pt"))["iterations"] == 10
    assert f"the folder it replaced is kept as {old} (only there: run)" in capsys.readouterr().out


def test_a_failed_shipment_leaves_the_old_folder_whole(tmp_path, monkeypatch):
    """A failure while the new folder is built (the export), or in the rename that puts it in place (after the old
    one was renamed aside): DEST is the old folder, byte for byte, and nothing is left beside it."""
    import errno

    from evaluation import modes

    run, dest = random_run(tmp_path / "run"), tmp_path / "shipped"
    ship_checkpoint.main([str(run), str(dest)])
    before = tree(dest)

    def export_fails(loaded, out_dir, formats):
        raise RuntimeError("the export failed")

    with monkeypatch.context() as m:
        m.setattr(modes, "export", export_fails)
        with pytest.raises(RuntimeError, match="the export failed"):
            ship_checkpoint.main([str(run), str(dest), "--force"])
    assert tree(dest) == before and sorted(os.listdir(tmp_path)) == ["run", "shipped"]
    rename = os.rename

    def into_place_fails(src, dst):
        if os.path.basename(src).startswith(".shipped.shipping-"):
            raise OSError(errno.EIO, "simulated I/O error")
        rename(src, dst)

    monkeypatch.setattr(os, "rename", into_place_fails)
    with pytest.raises(OSError, match="simulated I/O error"):
        ship_checkpoint.main([str(run), str(dest), "--force"])
    assert tree(dest) == before and sorted(os.listdir(tmp_path)) == ["run", "shipped"]


def test_diagnose_policy_stochastic_samples_the_policys_gaussian(tmp_path):
    import torch
    from tensordict import TensorDict

    import envs

    run = random_run(tmp_path / "run")
    args = diagnose_policy.parse_args(["--run", str(run), "--stochastic", "--seed", "3"])
    sample, cfg, _, runner = diagnose_policy.load(args)
    std = torch.arange(1, 19) * 0.1  # 0.1, 0.2, ..., 1.8: the actor's own std per action, not the default 1
    runner.alg.actor.distribution.std_param.data.copy_(std)
    mean, _, _, _ = diagnose_policy.load(diagnose_policy.parse_args(["--run", str(run)]))
    env = envs.LocoManipEnv(cfg.env)
    env.reset()
    obs = env.refresh_commands()
    obs = TensorDict({k: v[:1].expand(4000, -1) for k, v in obs.items()}, batch_size=[4000])  # one obs, 4000 draws
    with torch.inference_mode():
        a, mu = sample(obs), mean(obs)
    # the actions: N(mu, sigma^2) with the actor's sigma per action (a sampler with a unit std would fail)
    assert torch.allclose(a.mean(dim=0), mu[0], atol=4 * 1.8 / 4000 ** 0.5)
    assert torch.allclose(a.std(dim=0), std, rtol=0.06)


def test_diagnose_policy_reports_the_action_noise_in_joint_radians(tmp_path):
    import torch

    run = random_run(tmp_path / "run")
    args = diagnose_policy.parse_args(["--run", str(run), "env.actions.sigma=2.0",
                                       "env.actions.arm_scale=[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]"])
    _, _, _, runner = diagnose_policy.load(args)
    runner.alg.actor.distribution.std_param.data.copy_(torch.arange(1, 19) * 0.1)  # 0.1, 0.2, ..., 1.8
    lines = diagnose_policy.action_noise(runner)
    assert lines[0].startswith("action noise") and len(lines) == 19
    # rad = scale * std / sigma: the shoulder 0.1 * 0.1 / 2 = 0.005; the wrist rotation 0.6 * 0.6 / 2 = 0.18;
    # RH_KFE (the legs' 0.75) 0.75 * 1.8 / 2 = 0.675
    assert lines[1].split() == ["shoulder_rotation", "0.1000", "0.0050", "rad"]
    assert lines[6].split() == ["wrist_rotation", "0.6000", "0.1800", "rad"]
    assert lines[18].split() == ["RH_KFE", "1.8000", "0.6750", "rad"]


def test_diagnose_policy_samples_every_run_and_the_training_commands(tmp_path):
    run = random_run(tmp_path / "run")
    lines = diagnose_policy.main(["--run", str(run), "--every", "0.1", "--max-duration", "0.5",
                                  "--train-envs", "2", "--train-seconds", "0.1", "--anatomy-suites", "rotation",
                                  "--anatomy-starts", "1"])
    assert lines[0] == "iteration 0" and lines[1].startswith("action noise") and lines[2].split()[:2] == [
        "shoulder_rotation", "1.0000"]  # a fresh policy: the task's initial std 1.0
    assert lines[20].startswith("evaluation runs (torso-height termination 0.250 m)")
    names = [ln.split(":")[0] for ln in lines if ln.endswith("fall") or ln.endswith("fell")]
    assert len(names) == 11 and "circle_standing_0.1" in names  # 6 linear, 3 circle, 2 semicircle runs
    first = lines[[ln.split(":")[0] for ln in lines].index("linear_x_standing_0.05") + 1].split()
    assert len([ln for ln in lines if ln.startswith("  t ")]) == 11 * 5  # 0.5 s sampled every 0.1 s
    # 0.1 s after the spawn (torso 0.59 m, default arm pose): at most ~5 cm of fall, the elbow near 1.4 rad
    height, elbow = float(first[first.index("h") + 1]), float(first[first.index("arm") + 3])
    assert first[:2] == ["t", "0.1"] and abs(height - 0.59) < 0.1 and abs(elbow - 1.4) < 0.3
    on_limit = [ln for ln in lines if ln.startswith("  fraction of steps on a limit")]
    fractions = [float(x) for x in on_limit[0].split(":")[1].split()]
    assert len(fractions) == 6 and all(0.0 <= f <= 1.0 for f in fractions)
    # part 4, a standing task: the three rotation runs, standing only; 0.5 s ends before any scored step
    anatomy = lines[[k for k, ln in enumerate(lines) if ln.startswith("EE error anatomy")][0] + 1:]
    assert [ln.split(":")[0] for ln in anatomy] == [f"  rotation_{a}_standing_1" for a in "xyz"]
    assert "|offset|   0.0 variation   0.0 rms   0.0" in anatomy[0]


def test_diagnose_policy_counts_the_steps_each_action_lies_beyond_the_clamp(tmp_path):
    import torch

    run = random_run(tmp_path / "run", zero_actions=True)
    ck = torch.load(run / "model_7.pt", weights_only=False)
    bias = [k for k in ck["actor_state_dict"] if k.startswith("mlp.") and k.endswith(".bias")][-1]
    ck["actor_state_dict"][bias][0] = 2.0  # the shoulder rotation at 2 sigma_a on every step
    ck["actor_state_dict"][bias][10] = -1.5  # LH_HFE at -1.5 sigma_a
    ck["actor_state_dict"][bias][6] = 0.9  # LF_HAA inside the clamp
    torch.save(ck, run / "model_7.pt")
    lines = diagnose_policy.main(["--run", str(run), "--parts", "2", "--train-envs", "2", "--train-seconds", "0.1"])
    line = [ln for ln in lines if ln.startswith("  fraction of steps with the action beyond the clamp")][0]
    fractions = dict(zip(line.split(": ")[1].split()[::2], map(float, line.split(": ")[1].split()[1::2])))
    assert len(fractions) == 18 and fractions["shoulder_rotation"] == 1.0 and fractions["LH_HFE"] == 1.0
    assert sum(fractions.values()) == 2.0


def test_diagnose_policy_runs_only_the_parts_asked_for(tmp_path):
    run = random_run(tmp_path / "run")
    lines = diagnose_policy.main(["--run", str(run), "--parts", "2", "--train-envs", "2", "--train-seconds", "0.1"])
    assert lines[0] == "iteration 0" and lines[1] == "training commands (2 envs, 0.1 s)"
    assert not any(ln.startswith(("evaluation runs", "EE error anatomy")) for ln in lines)
    with pytest.raises(SystemExit, match="subset of 0,1,2,3,4, got '5'"):
        diagnose_policy.main(["--run", str(run), "--parts", "5"])


def test_offset_and_variation_split_the_error_into_its_mean_and_what_varies():
    """Run 0: errors (1, 0, 0) and (3, 0, 0) -> offset (2, 0, 0), variation 1, rms sqrt(5);
    run 1: (0, 3, 4) and an unscored (100, 100, 100) -> offset (0, 3, 4), variation 0, rms 5."""
    import torch

    err = torch.tensor([[[1.0, 0, 0], [0, 3, 4]], [[3, 0, 0], [100, 100, 100]]])  # (T=2, B=2, 3)
    valid = torch.tensor([[True, True], [True, False]])
    offset, variation, rms = diagnose_policy.offset_and_variation(err, valid)
    assert torch.allclose(offset, torch.tensor([[2.0, 0, 0], [0, 3, 4]]))
    assert torch.allclose(variation, torch.tensor([1.0, 0.0])) and torch.allclose(rms, torch.tensor([5 ** 0.5, 5.0]))
    # rms^2 = |offset|^2 + variation^2
    assert torch.allclose(rms ** 2, offset.norm(dim=-1) ** 2 + variation ** 2)


def test_settled_holds_shares_by_where_the_goal_is():
    """Four hold steps (d [m], goal x y z, goal distance from the shoulder): d 0.01 and 0.03 in front and near,
    0.3 behind (x -0.2), 0.6 far (0.9 m): within 20 mm 1/4, within 50 mm 2/4, median of (0.01, 0.03, 0.3, 0.6)
    = torch's lower middle 0.03 m; behind: one step (1/4), 0.3 m; far: one step, 0.6 m."""
    import torch

    holds = torch.tensor([[0.01, 0.5, 0.0, 0.0, 0.4], [0.03, 0.6, 0.1, 0.0, 0.5],
                          [0.30, -0.2, 0.0, 0.5, 0.6], [0.60, 0.9, 0.0, 0.3, 0.9]])
    lines = diagnose_policy.settled_holds(holds)
    assert "4 env steps" in lines[0]
    assert lines[1] == "  all: 1.000 of the steps; within 20 mm 0.250, within 50 mm 0.500, median 30 mm"
    assert lines[2] == ("  goal behind the shoulder (x < 0): 0.250 of the steps; within 20 mm 0.000, within 50 mm "
                        "0.000, median 300 mm")
    assert lines[3].endswith("0.250 of the steps; within 20 mm 0.000, within 50 mm 0.000, median 600 mm")
    assert diagnose_policy.settled_holds(torch.zeros(0, 5)) == ["  settled holds: none"]


def test_peak_frequency_finds_a_sine_beside_a_constant():
    """7 + sin(2 pi 4 t) sampled at 50 Hz for 2 s (bins of 0.5 Hz): the peak is at 4 Hz, the constant ignored."""
    import math

    import torch

    t = torch.arange(100) * 0.02
    assert diagnose_policy.peak_frequency(7.0 + torch.sin(2 * math.pi * 4.0 * t), 0.02) == 4.0
    assert math.isnan(diagnose_policy.peak_frequency(torch.ones(3), 0.02))


def test_diagnose_policy_gait_part_of_a_standing_policy_under_a_walk_command(tmp_path):
    """A policy whose actions are 0 holds the default pose (the walk-and-reach recipe offsets its legs from it):
    commanded to walk, every foot stays loaded through its swing phases; the static walk commands each foot
    in stance 3/4 of the time (swing fraction 0.25; 5 whole cycles at 1 Hz are scored)."""
    run = random_run(tmp_path / "run", task="anymal_d_arm_cpu", zero_actions=True)
    lines = diagnose_policy.main(["--run", str(run), "--max-duration", "0.1", "--train-envs", "2",
                                  "--train-seconds", "6", "--gait-command", "0.3,0,0", "--anatomy-suites", "rotation",
                                  "--anatomy-starts", "1"])
    part = lines[[k for k, ln in enumerate(lines) if ln.startswith("gait under the base command")][0]:]
    anatomy = part[[k for k, ln in enumerate(part) if ln.startswith("EE error anatomy")][0] + 1:]
    assert [ln.split(":")[0] for ln in anatomy] == [f"  rotation_{a}_{s}_1" for s in ("standing", "walking")
                                                    for a in "xyz"]  # a walking task: both states
    assert "feet LF LH RF RH" in part[0]
    contact, stance = (ln.split("; ")[k].split()[-4:] for k, ln in ((0, part[2]), (1, part[2])))
    assert contact == ["1.00"] * 4 and stance == ["0.75"] * 4
    assert part[3].split(";")[0].split()[-4:] == ["0.00"] * 4  # no swing step unloaded
    speed = [float(v) for v in part[1].split(";")[0].split()[-3:]]
    assert abs(speed[0]) < 0.05  # it does not walk


def _reach_solver(whole_body: bool):
    import argparse

    from deploy.baselines.kinematics import Kinematics
    from envs.tasks import load_task
    from robots import ROBOTS

    cfg = load_task("anymal_d_arm_cpu", []).env
    args = argparse.Namespace(iterations=300, pos_tol=0.01, rot_tol=0.087, min_height=0.40, max_tilt=0.3)
    return reachability.Solver(Kinematics(ROBOTS[cfg.robot.name]), cfg, args, whole_body), cfg


def test_reachability_reaches_the_pose_of_a_known_arm_configuration_and_not_a_far_one():
    """A goal made by forward kinematics of an in-limits arm pose (torso at rest) is reached from the default
    arm pose; a goal 2 m beyond it is not: its error is at least its distance from the shoulder minus the
    arm's reach."""
    import numpy as np

    solver, cfg = _reach_solver(whole_body=False)
    kin, arm = solver.kin, solver.arm
    q_arm = np.array(cfg.robot.default_arm_pos) + np.array([0.4, -0.3, 0.3, 0.5, 0.4, -0.6])
    assert np.all(q_arm > kin.lower[arm]) and np.all(q_arm < kin.upper[arm])
    kin.update(solver.configuration(q_arm, solver.height, 0.0, 0.0))
    pos_w, rot = kin.pose(kin.ee)
    goal_t = pos_w - np.array([0.0, 0.0, solver.t_height])  # world -> T of a torso at rest at the origin
    pos_err, angle = solver.solve(goal_t, rot, np.array(cfg.robot.default_arm_pos))
    assert pos_err <= 0.01 and angle <= 0.087
    far = goal_t + np.array([2.0, 0.0, 0.0])  # x 2.18 m in T, the shoulder at x 0.14 m
    pos_err, _ = solver.solve(far, rot, np.array(cfg.robot.default_arm_pos))
    assert pos_err > 0.8  # the arm (links < 1.2 m in all) ends at x < 0.14 + 1.2 m


def test_reachability_whole_body_reaches_the_pose_of_a_crouched_pitched_torso():
    """The EE pose of the default arm on a torso 0.1 m lower and pitched 0.2 rad is reached by the whole-body
    solver from the torso at rest (its torso height and tilt move the EE as the robot's do)."""
    import numpy as np

    body, cfg = _reach_solver(whole_body=True)
    kin, q_arm = body.kin, np.array(cfg.robot.default_arm_pos)
    kin.update(body.configuration(q_arm, body.height - 0.1, 0.0, 0.2))
    pos_w, rot = kin.pose(kin.ee)
    pos_err, angle = body.solve(pos_w - np.array([0.0, 0.0, body.t_height]), rot, q_arm)
    assert pos_err <= 0.01 and angle <= 0.087


def test_reachability_action_box_is_the_default_pose_plus_minus_the_scale_within_the_limits():
    """The arm targets a policy offsetting the default pose q_0 by s clamp(a, -1, 1) can command: [q_0 - s, q_0 + s]
    within the joint limits, per joint; none (the limits alone) for actions offset from the current joints.
    A goal made by forward kinematics of a pose inside the box is reached by the solver held in the box."""
    import numpy as np

    from envs.tasks import load_task

    lo, hi = np.array([-4.31, -1.72, 0.0, -4.71, -1.82, -1.57]), np.array([4.31, 1.72, 3.09, 4.71, 1.82, 4.71])
    v3 = load_task("anymal_d_arm_cpu", ["env.robot.default_arm_pos=[0,-0.7,1.4,0,-1,0]",
                                        "env.actions.arm_scale=1.0"]).env
    box_lo, box_hi = reachability.action_box(v3, lo, hi)
    np.testing.assert_allclose(box_lo, [-1.0, -1.7, 0.4, -1.0, -1.82, -1.0])  # -1 - 1 = -2 clipped to -1.82
    np.testing.assert_allclose(box_hi, [1.0, 0.3, 2.4, 1.0, 0.0, 1.0])
    per_joint = load_task("anymal_d_arm_cpu", ["env.robot.default_arm_pos=[0,0,1.57,0,0,0]",
                                               "env.actions.arm_scale=[3.14,1.72,1.57,3.14,1.82,3.14]"]).env
    box_lo, box_hi = reachability.action_box(per_joint, lo, hi)
    np.testing.assert_allclose(box_lo, [-3.14, -1.72, 0.0, -3.14, -1.82, -1.57])
    np.testing.assert_allclose(box_hi, [3.14, 1.72, 3.09, 3.14, 1.82, 3.14])
    assert reachability.action_box(load_task("anymal_d_arm_stand_cpu", []).env, lo, hi) is None
    # a clamp per joint widens or narrows that joint's box: s c = 1.0 x 2 on the shoulder's first joint, 0.5 on
    # the elbow (arm_scale 1.0): [0 - 2, 0 + 2] and [1.4 - 0.5, 1.4 + 0.5]
    clamped = load_task("anymal_d_arm_cpu", ["env.robot.default_arm_pos=[0,-0.7,1.4,0,-1,0]",
                                             "env.actions.arm_scale=1.0",
                                             "env.actions.clamp={shoulder_rotation: 2.0, elbow_flexion: 0.5}"]).env
    box_lo, box_hi = reachability.action_box(clamped, lo, hi)
    np.testing.assert_allclose(box_lo, [-2.0, -1.7, 0.9, -1.0, -1.82, -1.0])
    np.testing.assert_allclose(box_hi, [2.0, 0.3, 1.9, 1.0, 0.0, 1.0])

    solver, cfg = _reach_solver(whole_body=False)
    boxed = reachability.Solver(solver.kin, v3, solver.args, False, reachability.action_box(v3, lo, hi))
    q_arm = np.array([0.3, -0.9, 1.9, 0.4, -1.3, 0.5])  # inside v3's box
    boxed.kin.update(boxed.configuration(q_arm, boxed.height, 0.0, 0.0))
    pos_w, rot = boxed.kin.pose(boxed.kin.ee)
    pos_err, angle = boxed.solve(pos_w - np.array([0.0, 0.0, boxed.t_height]), rot, np.array(v3.robot.default_arm_pos))
    assert pos_err <= 0.01 and angle <= 0.087


def test_reachability_goal_orientations_are_the_commands_frames():
    """Without the random perturbation a goal's rotation is the reference frame: its z axis along the
    T-origin -> goal vector, its x axis pointing down (gravity made orthogonal to z). A quaternion handed to
    Pinocchio in the wrong component order (it takes w, x, y, z) fails this."""
    import numpy as np

    from envs.tasks import load_task

    cfg = load_task("anymal_d_arm_cpu", ["env.commands.ee.orientation_perturbation=0.0"]).env
    pos, rot, _ = reachability.goals(cfg, 20, seed=3)
    z = pos / np.linalg.norm(pos, axis=-1, keepdims=True)
    np.testing.assert_allclose(rot[:, :, 2], z, atol=1e-5)
    down = np.array([0.0, 0.0, -1.0]) + z[:, 2:3] * z  # (-e_z) - ((-e_z) . z) z = -e_z + z_z z
    np.testing.assert_allclose(rot[:, :, 0], down / np.linalg.norm(down, axis=-1, keepdims=True), atol=1e-5)
    np.testing.assert_allclose(np.linalg.det(rot), 1.0, atol=1e-6)


def test_reward_audit_rates_are_per_second_of_an_env(tmp_path, capsys):
    # a zero-action policy from the spawn: nobody falls in 0.3 s, so is_alive (1 per control step, times
    # weight x group scale x dt) earns exactly weight x scale per second under either physics, and a term of
    # zero weight earns nothing
    from envs.tasks import load_task

    run = random_run(tmp_path / "run", task="anymal_d_arm_stand_cpu", zero_actions=True)
    columns = reward_audit.main(["--checkpoint", str(run / "model_7.pt"), "--physics", "paper", "cpu_pgs",
                                 "--envs", "2", "--seconds", "0.3"])
    loco = load_task("anymal_d_arm_stand_cpu").env.rewards["loco"]
    names = [f"{g}/{t}" for g, group in load_task("anymal_d_arm_stand_cpu").env.rewards.items() for t in group.terms]
    assert list(columns) == ["run/model_7.pt @ paper", "run/model_7.pt @ cpu_pgs"]
    for rates, falls in columns.values():
        assert falls == 0.0 and len(rates) == len(names)
        assert float(rates[names.index("loco/is_alive")]) == pytest.approx(loco.terms["is_alive"].weight * loco.scale)
        assert float(rates[names.index("mani/ee_orient_coarse")]) == 0.0  # weight 0 until iteration 500
    out = capsys.readouterr().out
    assert "| loco/is_alive |" in out and "| terminations per env-minute | 0.000 | 0.000 |" in out


def test_convert_checkpoint_rewrites_an_old_file_as_plain_data_once(tmp_path):
    import numpy as np
    import torch

    import convert_checkpoint
    from multicritic_ppo.runner import CheckpointMismatch, read_checkpoint

    old = tmp_path / "model_3.pt"
    torch.save({"iterations": np.int64(4), "infos": {"mean": np.float64(0.5)}, "obs": np.arange(3.0),
                "actor_state_dict": {"w": torch.ones(2)}}, old)
    with pytest.raises(CheckpointMismatch, match="holds a Python object"):
        read_checkpoint(str(old))
    with pytest.raises(SystemExit, match="pass --trust"):
        convert_checkpoint.main([str(old)])
    convert_checkpoint.main([str(tmp_path), "--trust"])
    new = read_checkpoint(str(old))
    assert new["iterations"] == 4 and type(new["iterations"]) is int and new["infos"]["mean"] == 0.5
    assert torch.equal(new["obs"], torch.tensor([0.0, 1.0, 2.0], dtype=torch.float64))
    assert torch.equal(new["actor_state_dict"]["w"], torch.ones(2)) and (tmp_path / "model_3.pt.orig").exists()
    with pytest.raises(TypeError, match=r"checkpoint\['infos'\]\['x'\] is a datetime.date, which has no plain form"):
        import datetime

        convert_checkpoint.plain({"infos": {"x": datetime.date(2026, 12, 24)}})
