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
    assert len(opts.robustness_set) == 8 and opts.student is None  # the standard set; no student of its own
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
