"""play.py's options resolved once (evaluation.options): the modes they switch on, and the one place output
folders are chosen."""

import os

import pytest

import play
from evaluation import DEFAULT_CHECKPOINT
from evaluation.options import DEFAULT_DEPLOY_STARTS, DEFAULT_STARTS, output_dir, resolve

STAND = os.path.join(os.path.dirname(os.path.dirname(DEFAULT_CHECKPOINT)), "anymal_d_arm_stand_cpu")
ONNX = os.path.join(STAND, "exports", "policy.onnx")


def options(*argv):
    return resolve(play.parse_args(["--checkpoint", os.path.join(STAND, "model.pt"), *argv]))


def test_a_plain_call_runs_the_targets_and_the_robustness_table():
    opts = options()
    assert (opts.run_targets, opts.run_robustness, opts.starts) == (True, True, DEFAULT_STARTS)
    assert len(opts.robustness_set) == 9 and opts.student is None  # the standard set; no student of its own
    opts = options("--eval", "linear", "--perturb", "latency=1")
    assert (opts.run_targets, opts.run_robustness, opts.run_suites) == (False, False, True)
    assert opts.perturbation.name == "latency=1"
    export = options("--export", "onnx,jit")
    assert (export.export, export.run_suites, export.run_robustness) == (("onnx", "jit"), False, False)
    deploy = resolve(play.parse_args(["--onnx", ONNX]))
    assert (deploy.starts, deploy.controller, deploy.run_targets) == (DEFAULT_DEPLOY_STARTS, "policy", False)


def test_output_folders_are_chosen_in_one_place(tmp_path):
    base = str(tmp_path)
    assert output_dir(options("--eval", "linear"), base, "suites") == os.path.join(base, "eval")
    perturbed = options("--eval", "linear", "--perturb", "push=0.5,every=3")
    assert output_dir(perturbed, base, "suites") == os.path.join(base, "eval_push=0.5_every=3")
    assert output_dir(perturbed, base, "robustness") == os.path.join(base, "eval")  # beside the perturbed one
    assert output_dir(options("--compare", "policy,wbik"), base, "compare") == os.path.join(base, "eval_compare")
    assert output_dir(options("--export", "onnx"), base, "export") == os.path.join(base, "exports")
    given = options("--export", "onnx", "--out", str(tmp_path / "x"))
    assert output_dir(given, base, "export") == str(tmp_path / "x" / "exports")  # exports go under --out
    assert output_dir(given, base, "suites") == output_dir(given, base, "compare") == str(tmp_path / "x")


def test_contradicting_options_are_one_line_errors():
    with pytest.raises(SystemExit, match="--robustness and --no-robustness contradict"):
        options("--robustness", "--no-robustness")
    with pytest.raises(SystemExit, match="--compare runs in the env on its own"):
        options("--compare", "wbik", "--export", "onnx")
    with pytest.raises(SystemExit, match="--controller picks what the --onnx deployment loop runs"):
        options("--controller", "wbik")


def test_the_ground_is_checked_and_named_in_the_output_folder(tmp_path):
    from envs.tasks import load_task
    from evaluation.environment import Ground, eval_env_cfg

    base = str(tmp_path)
    rough = options("--terrain", "rough", "--eval", "linear")
    assert output_dir(rough, base, "suites") == os.path.join(base, "eval_rough")  # beside the plane's eval
    assert output_dir(options("--terrain", "rough", "--terrain-level", "2", "--compare", "wbik"), base,
                      "compare") == os.path.join(base, "eval_compare_rough2")
    assert options("--terrain", "rough").run_targets is False  # a ground asked for: the suites, not the targets
    task = load_task("anymal_d_arm_cpu", [])
    terrain = eval_env_cfg(task, 2, ground=Ground("rough")).terrain
    assert (terrain.type, terrain.fixed_level, terrain.curriculum) == ("rough", task.env.terrain.num_levels - 1, False)
    assert Ground("rough", 1).name(task) == f"rough level 1 of {task.env.terrain.num_levels - 1}"
    assert eval_env_cfg(task, 2).terrain.type == "plane"  # the default ground
    for argv, message in ((["--terrain-level", "1", "--eval", "linear"], "a terrain level needs the rough terrain"),
                          (["--terrain", "rough", "--targets"], "--targets runs both grounds itself"),
                          (["--terrain", "rough", "--terrain-level", "-1"], "--terrain-level must be >= 0")):
        with pytest.raises(SystemExit, match=message):
            options(*argv)
    assert resolve(play.parse_args(["--onnx", ONNX, "--terrain", "rough"])).ground == Ground("rough")


WALK_ONNX = os.path.join(os.path.dirname(STAND), "anymal_d_arm_walk_cpu", "exports", "policy.onnx")
WALK = os.path.join(os.path.dirname(STAND), "anymal_d_arm_walk_cpu", "model.pt")


def test_bad_values_are_refused_before_anything_runs(tmp_path):
    cases = [(["--eval", ""], "--eval '' names nothing"), (["--compare", " , "], "--compare ' , ' names nothing"),
             (["--robustness", "latency=1;push=0.5;latency=1"], "names latency=1 twice"),
             (["--max-duration", "5", "--eval", "linear"], "--max-duration 5 s ends before any scored step"),
             (["--max-duration", "nan", "--eval", "linear"], "ends before any scored step"),
             (["--path", str(tmp_path / "nowhere.yaml")], "--path .*nowhere.yaml: no such path file"),
             (["--perturb", "latency=1000"], "must be an integer in")]
    for argv, message in cases:
        with pytest.raises(SystemExit, match=message):
            options(*argv)


def test_an_onnx_card_must_fit_what_the_deploy_loop_runs():
    with pytest.raises(SystemExit, match="controls the legs.*cannot run as --controller policy.*--controller decoupled"):
        resolve(play.parse_args(["--onnx", WALK_ONNX]))
    with pytest.raises(SystemExit, match="controls the whole body.*cannot run as --controller decoupled"):
        resolve(play.parse_args(["--onnx", ONNX, "--controller", "decoupled"]))
    assert resolve(play.parse_args(["--onnx", WALK_ONNX, "--controller", "decoupled"])).controller == "decoupled"
    assert resolve(play.parse_args(["--onnx", ONNX, "--controller", "wbik"])).controller == "wbik"  # its robot only


def test_a_student_of_another_task_is_refused():
    with pytest.raises(SystemExit, match="--student .* was trained on the task anymal_d_arm_walk_cpu .* "
                                         "anymal_d_arm_stand_cpu"):
        options("--targets", "--student", WALK)


def test_outputs_are_checked_first_and_never_mixed(tmp_path, capsys):
    from evaluation.options import prepare_outputs

    opts = options("--eval", "linear")
    with pytest.raises(SystemExit, match="cannot write the evaluation's output into /dev/null/x: /dev/null is not a folder"):
        prepare_outputs(opts, ["/dev/null/x"])
    earlier = tmp_path / "eval"
    earlier.mkdir()
    (earlier / "metrics.json").write_text("[]")
    with pytest.raises(SystemExit, match="eval already holds metrics.json .*--overwrite to set it aside"):
        prepare_outputs(opts, [str(earlier), str(tmp_path / "fresh")])
    assert not (tmp_path / "fresh").exists()  # refused before anything was made
    prepare_outputs(options("--eval", "linear", "--overwrite"), [str(earlier)])
    (aside,) = [p for p in tmp_path.iterdir() if p.name.startswith("eval.replaced-")]
    assert (aside / "metrics.json").read_text() == "[]" and not earlier.exists()  # set aside whole, not lost
    assert "kept as" in capsys.readouterr().out


def test_an_export_folder_takes_only_its_own_iteration_again(tmp_path):
    import shutil

    from evaluation.options import prepare_outputs

    exports = tmp_path / "exports"
    shutil.copytree(os.path.dirname(ONNX), exports)  # the stand policy's export: iteration 751
    opts = options("--export", "onnx")
    prepare_outputs(opts, [str(exports)], (str(exports), 751, "anymal_d_arm_stand_cpu"))  # the same: rewritten
    with pytest.raises(SystemExit, match="exports already holds policy.onnx, policy.pt"):
        prepare_outputs(opts, [str(exports)], (str(exports), 0, "anymal_d_arm_stand_cpu"))  # iteration 0's: refused


def test_a_path_beyond_the_goal_ball_is_warned_about(tmp_path, capsys):
    import yaml

    from deploy.trajectories import load_path
    from envs.tasks import load_task
    from evaluation.modes import warn_unreachable

    far = tmp_path / "far.yaml"  # 3 m ahead of the torso: the training goals are within 1 m of the shoulder
    far.write_text(yaml.safe_dump({"times": [0, 5], "xyz": [[0.6, 0, 0.3], [3.0, 0, 0.3]], "quat": [[1, 0, 0, 0]] * 2}))
    near = tmp_path / "near.yaml"
    near.write_text(yaml.safe_dump({"times": [0, 5], "xyz": [[0.6, 0, 0.3], [0.7, 0, 0.3]], "quat": [[1, 0, 0, 0]] * 2}))
    cfg = load_task("anymal_d_arm_stand_cpu", [])
    (warning,) = warn_unreachable(cfg, [load_path(str(far)), load_path(str(near))])
    # the shoulder site sits at (0.1425, 0, 0.3015) m in B: |(3.0, 0, 0.3) - it| = 2.8575 m
    assert "path 'far' goes 2.86 m from the shoulder" in warning and "radius 1 m" in warning


def test_the_decoupled_baselines_legs_are_checked_before_any_controller_runs():
    with pytest.raises(SystemExit, match="--legs .* was not trained with env.actions.hold_arm"):
        options("--compare", "policy,decoupled", "--legs", os.path.join(STAND, "model.pt"))
    assert options("--compare", "policy,decoupled", "--legs", WALK).legs == WALK
