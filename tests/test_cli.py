"""The CLIs at the command line (subprocesses): a user error is a message, not a traceback, exit status 2;
``--debug`` shows the traceback. Library code raises typed errors (``cfg.cli`` turns them into messages)."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHIPPED = os.path.join(ROOT, "checkpoints", "anymal_d_arm_stand_cpu", "model.pt")


def run(*args, cwd=ROOT):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    with open(SHIPPED, "rb") as f:
        (d / "model_3.pt").write_bytes(f.read()[:2000])  # a truncated checkpoint
    (d / "policy.onnx").write_text("not a model\n")
    return d


@pytest.mark.parametrize("case", ["resume_missing", "truncated", "other_task", "onnx_text", "bad_suite", "device_name",
                                  "device_cuda", "play_device", "log_root_file", "perturb", "run_missing",
                                  "onnx_missing"])
def test_user_errors_are_one_message(case, bad_files, tmp_path):
    import torch

    if case == "device_cuda" and torch.cuda.is_available():
        pytest.skip("this machine has a GPU")
    args, expected = {
        "resume_missing": (["train.py", "--task", "anymal_d_arm_fixed", "--resume", "no_such_run", "--log_root",
                            str(tmp_path)], "no run 'no_such_run'"),
        "truncated": (["play.py", "--checkpoint", str(bad_files / "model_3.pt")], "is not a readable checkpoint"),
        "other_task": (["play.py", "--checkpoint", SHIPPED, "--task", "anymal_d_arm", "--eval", "linear"],
                       "task: checkpoint 'anymal_d_arm_stand_cpu', this run 'anymal_d_arm'"),
        "onnx_text": (["play.py", "--onnx", str(bad_files / "policy.onnx"), "--out", str(tmp_path)], "error: "),
        "bad_suite": (["play.py", "--eval", "circel"], "did you mean circle"),
        "device_name": (["train.py", "--task", "anymal_d_arm_fixed", "--device", "gpu7", "--log_root", str(tmp_path)],
                        "error: 'gpu7' is not a torch device; use cpu, cuda or cuda:<index>"),
        "device_cuda": (["train.py", "--task", "anymal_d_arm_fixed", "--device", "cuda:0", "--log_root", str(tmp_path)],
                        "sees no CUDA GPU; use --device cpu"),
        "play_device": (["play.py", "--device", "gpu7", "--out", str(tmp_path)], "'gpu7' is not a torch device"),
        "log_root_file": (["train.py", "--task", "anymal_d_arm_fixed", "--log_root", str(bad_files / "policy.onnx"),
                           "--num_envs", "2"], "error: cannot create the run folder"),
        "perturb": (["play.py", "--perturb", "payload=-1", "--out", str(tmp_path)], "payload (EE payload [kg]) must be"),
        "run_missing": (["play.py", "--run", str(tmp_path / "no_run"), "--out", str(tmp_path)], "no checkpoint"),
        "onnx_missing": (["play.py", "--onnx", str(tmp_path / "none.onnx"), "--out", str(tmp_path)],
                         "none.onnx: no such file"),
    }[case]
    result = run(*args)
    assert result.returncode != 0, result.stdout[-1000:]
    assert expected in result.stderr, result.stderr[-2000:]
    assert "Traceback" not in result.stderr
    assert not os.listdir(tmp_path)  # nothing written


def test_debug_shows_the_traceback(bad_files):
    result = run("play.py", "--checkpoint", str(bad_files / "model_3.pt"), "--debug")
    assert result.returncode != 0 and "Traceback" in result.stderr and "CheckpointMismatch" in result.stderr
