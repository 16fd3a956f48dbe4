"""play.py end to end on a randomly initialised policy: every suite, exports, video, deployment loop."""

import json
import os

import pytest
import torch

import envs
import play
from evaluation import DEFAULT_CHECKPOINT, DEFAULT_STUDENT, checkpoint_info, load_config, load_policy
from envs.tasks import load_task
from envs.eval import SUITES
from multicritic_ppo import Runner, to_rsl_rl
from multicritic_ppo.runner import completed_iterations, read_checkpoint
from ppo_fixtures import zero_last_layer

SMALL = ["train.actor.hidden_dims=[32, 32]", "train.critic.hidden_dims=[32, 32]"]


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    """A randomly initialised stand policy saved as a run folder (config.yaml + model_0.pt)."""
    run = tmp_path_factory.mktemp("run")
    cfg = load_task("anymal_d_arm_stand", ["env.sim.num_envs=2", *SMALL])
    runner = Runner(envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env)), to_rsl_rl(cfg.train), log_dir=None,
                    meta={"task": "anymal_d_arm_stand", "mode": "rl"})
    runner.save(str(run / "model_0.pt"))
    from multicritic_ppo.runs import write_config
    write_config(str(run), cfg)
    return run


def test_every_suite_writes_json_table_and_plots(checkpoint, tmp_path):
    out = tmp_path / "eval"
    play.main(["--run", str(checkpoint), "--eval", "all", "--states", "standing,walking", "--max-duration", "7.5",
               "--starts", "1", "--out", str(out), "--no-progress"])
    recs = json.load(open(out / "metrics.json"))
    assert {r["suite"] for r in recs} == set(SUITES)
    keys = {"suite", "state", "speed", "start", "dr", "dtheta", "dr_dot", "dtheta_dot", "dr_rmse", "dtheta_rmse",
            "height_mean", "height_min", "falls", "approach_falls", "duration_s"}
    assert all(keys <= set(r) for r in recs)
    assert {r["state"] for r in recs} == {"standing", "walking"}
    assert all(r["start"] == 0 for r in recs) and len({r["name"] for r in recs}) == len(recs)  # one per run
    table = open(out / "tables.md").read()
    assert "| Linear | standing | 0.05 |" in table and "| Workspace sweep | walking |" in table
    assert "falls/starts (approach)" in table and "/6 (" in table  # linear standing: 6 paths x 1 start
    pngs = [f for f in os.listdir(out) if f.endswith(".png")]
    assert len(pngs) >= len(recs) and "gait_transfer_walking_0.2_feet.png" in pngs


def test_export_and_deployment_loop(checkpoint, tmp_path):
    play.main(["--run", str(checkpoint), "--export", "onnx,jit", "--out", str(tmp_path), "--no-progress"])
    onnx = tmp_path / "exports" / "policy.onnx"
    assert onnx.exists() and (tmp_path / "exports" / "policy.pt").exists()
    play.main(["--onnx", str(onnx), "--eval", "linear", "--max-duration", "7.1", "--starts", "2",
               "--out", str(tmp_path / "s2s")])
    res = json.load(open(tmp_path / "s2s" / "sim_to_sim.json"))
    assert list(res) == ["400 Hz newton", "1000 Hz newton"] and len(res["400 Hz newton"]) == 12
    assert [(r["name"], r["start"]) for r in res["400 Hz newton"]] == [(r["name"], r["start"]) for r in res["1000 Hz newton"]]
    assert sorted({r["start"] for r in res["400 Hz newton"]}) == [0, 1]
    assert "| linear_x_0.05 |" in open(tmp_path / "s2s" / "sim_to_sim.md").read()
    play.main(["--onnx", str(onnx), "--eval", "linear", "--max-duration", "7.1", "--starts", "1"])  # no --out: next to the ONNX
    assert (tmp_path / "exports" / "eval" / "sim_to_sim.json").exists()


def test_video_is_written(checkpoint, tmp_path):
    video = tmp_path / "run.mp4"
    play.main(["--run", str(checkpoint), "--eval", "linear", "--max-duration", "7.1", "--video", str(video),
               "--starts", "1", "--out", str(tmp_path / "e"), "--no-progress"])
    import imageio.v2 as imageio
    frames = imageio.get_reader(str(video)).count_frames()
    assert video.stat().st_size > 1000 and frames >= 10


def test_viewer_without_display_says_so(checkpoint, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    play.main(["--run", str(checkpoint), "--viewer", "--no-progress"])
    assert "needs a display" in capsys.readouterr().out


def test_same_starts_give_the_same_records_across_invocations(tmp_path):
    """The shipped policy, two invocations, and a third whose batch holds other runs too: start k is the same
    initial state, and the records are the same (bit for bit; in another batch to float32 rounding, which the
    finite-difference velocities amplify to ~1e-4 relative: kernels round differently for other batch sizes; the
    jerk's third difference amplifies it ten times more, 1.3e-3 measured)."""
    args = ["--max-duration", "7.2", "--starts", "2", "--no-progress"]
    outs = []
    for k, suites in enumerate(("circle", "circle", "semicircle,circle")):
        play.main([*args, "--eval", suites, "--out", str(tmp_path / str(k))])
        recs = json.load(open(tmp_path / str(k) / "metrics.json"))
        outs.append({(r["name"], r["start"]): r for r in recs})
    assert outs[0] == outs[1]
    assert len(outs[0]) == 6
    for key, rec in outs[0].items():
        numbers = {k for k, v in rec.items() if isinstance(v, float)}
        jerk = {"ee_jerk", "ee_jerk_rmse"} & numbers
        assert {k: outs[2][key][k] for k in numbers - jerk} == pytest.approx(
            {k: rec[k] for k in numbers - jerk}, rel=1e-3), key
        assert {k: outs[2][key][k] for k in jerk} == pytest.approx({k: rec[k] for k in jerk}, rel=1e-2), key
        assert {k: v for k, v in outs[2][key].items() if k not in numbers} == {
            k: v for k, v in rec.items() if k not in numbers}
    first, second = outs[0][("circle_standing_0.1", 0)], outs[0][("circle_standing_0.1", 1)]
    assert first["falls"] == second["falls"] == 0 and first["dr"] != second["dr"]  # two different starts


def test_own_path_file_runs_in_the_env_suites_and_the_deploy_loop(checkpoint, tmp_path):
    import yaml

    quat = [[0.7071068, 0.0, 0.7071068, 0.0], [0.6532815, 0.2705981, 0.6532815, 0.2705981]]  # a turn about x of T
    path = tmp_path / "turn.yaml"
    path.write_text(yaml.safe_dump({"times": [0.0, 2.0], "xyz": [[0.6, 0.0, 0.3], [0.6, 0.1, 0.3]], "quat": quat}))
    play.main(["--run", str(checkpoint), "--path", str(path), "--starts", "2", "--max-duration", "7.5",
               "--out", str(tmp_path / "e"), "--no-progress"])
    recs = json.load(open(tmp_path / "e" / "metrics.json"))
    assert [(r["suite"], r["name"], r["start"]) for r in recs] == [("path", "turn_standing_1", 0),
                                                                     ("path", "turn_standing_1", 1)]
    assert "| Own path | standing |" in open(tmp_path / "e" / "tables.md").read()
    play.main(["--run", str(checkpoint), "--export", "onnx", "--out", str(tmp_path), "--no-progress"])
    play.main(["--onnx", str(tmp_path / "exports" / "policy.onnx"), "--path", str(path), "--max-duration", "7.1",
               "--starts", "1", "--out", str(tmp_path / "s2s")])
    res = json.load(open(tmp_path / "s2s" / "sim_to_sim.json"))
    assert [r["name"] for r in res["400 Hz newton"]] == ["turn_1"]
    with pytest.raises(SystemExit, match="times must start at 0"):
        path.write_text(yaml.safe_dump({"times": [1.0, 2.0], "xyz": [[0, 0, 0]] * 2, "quat": quat}))
        play.main(["--run", str(checkpoint), "--path", str(path)])


def test_bad_states_and_starts_are_clear_errors(checkpoint, capsys):
    with pytest.raises(SystemExit, match=r"unknown evaluation state\(s\) \['standng'\] \(did you mean standing\?\)"):
        play.main(["--run", str(checkpoint), "--states", "standng"])
    with pytest.raises(SystemExit, match="--starts must be >= 1"):
        play.main(["--run", str(checkpoint), "--starts", "0"])


def test_missing_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        play.main(["--run", str(tmp_path)])


def test_shipped_default_policy_evaluates(tmp_path):
    """`python play.py` with no arguments evaluates the shipped checkpoint."""
    out = tmp_path / "default"
    play.main(["--eval", "linear", "--max-duration", "7.5", "--starts", "3", "--out", str(out), "--no-progress"])
    recs = json.load(open(out / "metrics.json"))
    # 0.5 s of each line, standing: 0.0021-0.0118 m (mean 0.0055) for the shipped v7 at 5987 (the protocol's standing
    # lines, 32 starts: 0.0120 m); v6's 3599, shipped before it, had 0.045 m: the bound tells them apart
    assert len(recs) == 18 and all(r["falls"] == 0 and r["dr"] < 0.025 for r in recs)


# the shipped stand policy's records of `play.py --eval linear --starts 1 --max-duration 7.5` (0.5 s of each line
# standing) as the evaluation computed them before it became the `evaluation` package (there: to the last digit)
# -- (dr [m], dtheta [deg], dr_dot [m/s], dtheta_dot [rad/s], dr_max [m], torso height min [m]) per run
PINNED_STAND = {
    "linear_x_standing_0.05": (0.0147840, 3.28901, 0.0118774, 0.0357220, 0.0156263, 0.412357),
    "linear_y_standing_0.05": (0.0137208, 3.17772, 0.00916238, 0.0501454, 0.0139884, 0.411702),
    "linear_z_standing_0.05": (0.0119398, 2.82129, 0.0120619, 0.0565126, 0.0135246, 0.412291),
    "linear_x_standing_0.1": (0.0159990, 3.42679, 0.0222152, 0.0412417, 0.0178763, 0.412368),
    "linear_y_standing_0.1": (0.0140206, 3.22399, 0.0144791, 0.0657588, 0.0147767, 0.411222),
    "linear_z_standing_0.1": (0.0102949, 2.53721, 0.0173466, 0.0662477, 0.0132150, 0.412285),
}


def test_shipped_stand_policy_metrics_are_pinned(tmp_path):
    """The evaluation's numbers stay what they were: the shipped stand policy's short linear runs against the
    records pinned above (to 1e-3 relative, the velocity errors to 1e-2: another machine's float32 kernels round
    differently, and the finite differences amplify it), every run scored 0.5 s (25 steps) without a fall."""
    stand = os.path.join(os.path.dirname(os.path.dirname(DEFAULT_CHECKPOINT)), "anymal_d_arm_stand_cpu", "model.pt")
    play.main(["--checkpoint", stand, "--eval", "linear", "--states", "standing", "--starts", "1", "--max-duration",
               "7.5", "--no-robustness", "--no-targets", "--out", str(tmp_path), "--no-progress"])
    recs = {r["name"]: r for r in json.load(open(tmp_path / "metrics.json"))}
    assert sorted(recs) == sorted(PINNED_STAND)
    for name, (dr, dtheta, dr_dot, dtheta_dot, dr_max, height_min) in PINNED_STAND.items():
        r = recs[name]
        assert (r["duration_s"], r["falls"], r["start"]) == (0.5, 0, 0), name
        assert [r["dr"], r["dtheta"], r["dr_max"], r["height_min"]] == pytest.approx(
            [dr, dtheta, dr_max, height_min], rel=1e-3), name
        assert [r["dr_dot"], r["dtheta_dot"]] == pytest.approx([dr_dot, dtheta_dot], rel=1e-2), name


@pytest.mark.parametrize("shipped", ["policy", "student"])
def test_shipped_checkpoints_fit_their_task_and_their_onnx_is_the_policy(shipped):
    """The shipped policy and its distilled student (the deployment artefact) load into their task; each ONNX
    file is its checkpoint's policy, and the student's reads the policy observations only, in the control frame
    its teacher ended in."""
    import numpy as np
    import onnxruntime as ort

    from deploy.controller import Card

    path = DEFAULT_CHECKPOINT if shipped == "policy" else DEFAULT_STUDENT
    task, iteration, mode = checkpoint_info(path)
    teacher_task, teacher_iteration, _ = checkpoint_info(DEFAULT_CHECKPOINT)
    assert task == teacher_task  # play.py --targets pairs them by task
    loaded = read_checkpoint(path)
    assert not any("optimizer" in k for k in loaded)
    # a student's curricula count on from the shipped teacher's: it was distilled from that teacher
    assert iteration == completed_iterations(loaded) + (teacher_iteration if shipped == "student" else 0)
    cfg = load_config(task, os.path.dirname(path), [])
    _, runner, _ = load_policy(task, cfg, path, "cpu")
    module = runner.alg.get_policy().as_onnx().eval()
    x = torch.randn(64, module.input_size, generator=torch.Generator().manual_seed(0))
    session = ort.InferenceSession(os.path.join(os.path.dirname(path), "exports", "policy.onnx"))
    with torch.inference_mode():
        expected = module(x).numpy()
    # float32: the rounding of a 3-layer MLP grows with its outputs' scale (|a| up to ~10 here), so the absolute
    # tolerance is relative to it
    atol = 1e-5 * max(1.0, float(np.abs(expected).max()))
    np.testing.assert_allclose(session.run(None, {"obs": x.numpy()})[0], expected, rtol=1e-5, atol=atol)
    card = Card.from_session(session)
    assert card.obs_groups == (["policy"] if shipped == "student" else ["policy", "privileged"])
    assert card.use_control_frame and mode == ("distillation" if shipped == "student" else "rl")


def test_perturbed_evaluation_and_robustness_table(checkpoint, tmp_path):
    out = tmp_path / "e"
    play.main(["--run", str(checkpoint), "--eval", "linear", "--perturb", "latency=1", "--starts", "1",
               "--max-duration", "7.2", "--out", str(out), "--no-progress"])
    assert {r["perturbation"] for r in json.load(open(out / "metrics.json"))} == {"latency=1"}
    header = open(out / "tables.md").read().split("\n\n")[0].splitlines()
    assert header[0].startswith(f"Policy: {checkpoint}") and "iteration" in header[0]  # what was evaluated
    assert header[1:3] == ["Random starts per run: 1.", "Under the perturbation latency=1."]
    assert header[3].startswith("**Cut by --max-duration: 6 run(s) end before their path does")  # 7.2 s of 17
    out = tmp_path / "r"
    play.main(["--run", str(checkpoint), "--robustness", "push=0.3,every=1;payload=1", "--starts", "2",
               "--max-duration", "7.2", "--out", str(out), "--no-progress"])
    recs = json.load(open(out / "robustness.json"))
    by = {p: sorted((r["name"], r["start"]) for r in recs if r["perturbation"] == p)
          for p in ("none", "push=0.3,every=1", "payload=1")}
    assert len(recs) == 18 and by["none"] == by["push=0.3,every=1"] == by["payload=1"]  # 3 lines x 2 starts each
    assert {name for name, _ in by["none"]} == {"linear_x_standing_0.1", "linear_y_standing_0.1", "linear_z_standing_0.1"}
    table = open(out / "robustness.md").read()
    assert "| none |" in table and "| push=0.3,every=1 |" in table and "| payload=1 |" in table
    with pytest.raises(SystemExit, match="unknown key 'pusj'"):
        play.main(["--run", str(checkpoint), "--perturb", "pusj=1"])


def test_compare_runs_each_controller_on_the_same_starts(checkpoint, tmp_path):
    """--compare: the policy (a standing task: standing runs only), the decoupled baseline (a legs-only
    policy + the arm IK, standing and walking) and the whole-body IK (standing) on the same runs and starts;
    the Table-3-shaped comparison.md names each with the paper's row. A legs checkpoint that was not trained
    legs-only is a clear error."""
    legs = tmp_path / "legs"
    legs.mkdir()
    cfg = load_task("anymal_d_arm_walk_cpu", ["env.sim.num_envs=2", *SMALL])
    runner = Runner(envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env)), to_rsl_rl(cfg.train), log_dir=None,
                    meta={"task": "anymal_d_arm_walk_cpu", "mode": "rl"})
    runner.save(str(legs / "model_0.pt"))
    from multicritic_ppo.runs import write_config
    write_config(str(legs), cfg)
    out = tmp_path / "compare"
    play.main(["--run", str(checkpoint), "--compare", "policy,decoupled,wbik", "--legs", str(legs / "model_0.pt"),
               "--eval", "circle", "--starts", "1", "--max-duration", "7.1", "--out", str(out), "--no-progress"])
    recs = json.load(open(out / "metrics.json"))
    seen = {(r["controller"], r["state"]) for r in recs}
    assert seen == {("policy", "standing"), ("decoupled", "standing"), ("decoupled", "walking"), ("wbik", "standing")}
    assert sum(r["controller"] == "wbik" for r in recs) == 3  # 3 speeds x 1 start
    table = open(out / "comparison.md").read()
    assert "| Circular | whole-body policy |" in table and "*paper: Ma [12]*" in table and "*paper: Whole-body MPC*" in table
    assert "### wbik" in open(out / "tables.md").read()
    # one controller again into the same folder: refused; with --overwrite the old comparison is set aside whole
    # and the new one holds only what this call measured (deterministic: the same wbik records)
    again = ["--run", str(checkpoint), "--compare", "wbik", "--eval", "circle", "--starts", "1", "--max-duration",
             "7.1", "--out", str(out), "--no-progress"]
    with pytest.raises(SystemExit, match="compare already holds comparison.md"):
        play.main(again)
    play.main([*again, "--overwrite"])
    wbik = json.load(open(out / "metrics.json"))
    assert sorted(map(json.dumps, wbik)) == sorted(json.dumps(r) for r in recs if r["controller"] == "wbik")
    (aside,) = [p for p in tmp_path.iterdir() if p.name.startswith("compare.replaced-")]
    assert json.load(open(aside / "metrics.json")) == recs
    with pytest.raises(SystemExit, match="not trained with env.actions.hold_arm"):
        play.main(["--run", str(checkpoint), "--compare", "decoupled", "--legs", str(checkpoint / "model_0.pt"),
                   "--out", str(tmp_path / "bad"), "--no-progress"])
    with pytest.raises(SystemExit, match="unknown controller 'wbk'"):
        play.main(["--run", str(checkpoint), "--compare", "policy,wbk"])


def saved_run(path, task: str, extra=(), distill: bool = False):
    """A run folder with a policy of ``task`` (a student when ``distill``) whose actions are 0: with the
    walk-and-reach recipe's actions (offsets from the default pose) its targets are the default pose: it stands,
    so every run is scored."""
    from multicritic_ppo import to_rsl_rl_distillation
    from multicritic_ppo.runs import write_config

    path.mkdir()
    cfg = load_task(task, ["env.sim.num_envs=2", *SMALL, *extra])
    make = to_rsl_rl_distillation if distill else to_rsl_rl
    runner = Runner(envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env)), make(cfg.train), log_dir=None,
                    meta={"task": task, "mode": "distillation" if distill else "rl"})
    zero_last_layer(runner.alg.get_policy())
    runner.save(str(path / "model_0.pt"))
    write_config(str(path), cfg)
    return path


def test_targets_evaluates_the_policy_its_student_and_the_deploy_loop(tmp_path):
    """--targets: the suites, the robustness table, the student on the same runs, the student's ONNX in the
    deploy loop at 400 Hz and 1 kHz, and targets.md with every row it could measure (walking not asked here)."""
    teacher = saved_run(tmp_path / "teacher", "anymal_d_arm_cpu")
    student = saved_run(tmp_path / "student", "anymal_d_arm_cpu", ["env.observations.noise=true",
                                                                  "env.observations.clean_copy=true"], distill=True)
    out = tmp_path / "eval"
    play.main(["--run", str(teacher), "--targets", "--student", str(student), "--eval", "linear",  # its latest
               "--states", "standing", "--robustness", "latency=1", "--starts", "1", "--max-duration", "7.04",
               "--out", str(out), "--no-progress"])  # 2 control steps scored after the approach and settle
    assert len(json.load(open(out / "metrics.json"))) == len(json.load(open(out / "student" / "metrics.json"))) == 6
    # the robustness table as asked for the policy; the student under the targets' push and latency, from the
    # same starts (the robustness suite's 3 standing lines x 1 start per condition)
    robust = json.load(open(out / "robustness.json"))
    assert sorted({r["perturbation"] for r in robust}) == ["latency=1", "none"] and len(robust) == 6
    s_robust = json.load(open(out / "student" / "robustness.json"))
    assert sorted({r["perturbation"] for r in s_robust}) == ["latency=1", "none", "push=0.5,every=3",
                                                             "push=1,every=3"]
    assert len(s_robust) == 12 and {r["start"] for r in s_robust} == {r["start"] for r in robust}
    deploy = json.load(open(out / "deploy" / "sim_to_sim.json"))
    # the reference physics, the fast one and, since the recipe trains at 200 Hz PGS, its own training physics
    assert set(deploy) == {"400 Hz newton", "1000 Hz newton", "200 Hz pgs it 10"}
    assert all(len(recs) == 3 for recs in deploy.values())  # 3 lines x 1 start
    rows = {line.split(" | ")[0].lstrip("| "): line for line in open(out / "targets.md").read().splitlines()
            if line.startswith("| ")}
    assert rows["walking, linear dr / dtheta"].endswith("| not measured |")
    assert not (out / "rough").exists()  # the rough-terrain rows are walking rows: not asked here
    assert rows["pushes of 0.5 m/s every 3 s: falls (worst suite)"].endswith("| not measured |")  # not asked
    for measured in ("standing, linear dr / dtheta", "torso height while tracking (worst suite)",
                     "20 ms latency (1 control step): dr / unperturbed dr",
                     "distilled student: pushes of 0.5 m/s every 3 s: falls (worst suite)",
                     "distilled student: 20 ms latency (1 control step): dr / unperturbed dr",
                     "torch-free deploy loop at 1 kHz vs 400 Hz: change of mean dr / dtheta",
                     "distilled student: dr / dtheta vs the teacher"):
        assert not rows[measured].endswith("| not measured |"), rows[measured]
    with pytest.raises(SystemExit, match="--targets evaluates in the env unperturbed"):
        play.main(["--run", str(teacher), "--targets", "--perturb", "latency=1"])
    with pytest.raises(SystemExit, match="--student is evaluated by --targets"):
        play.main(["--run", str(teacher), "--eval", "linear", "--student", str(student / "model_0.pt")])
