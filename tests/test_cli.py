"""The CLIs' error boundary (``cfg.cli.run_cli``, in process; a few cases through the interpreter): a user error
is a message, not a traceback, exit status 2; ``--debug`` shows the traceback. Library code raises typed errors (``cfg.cli`` turns them into messages)."""

import os
import pathlib
import pickle
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHIPPED = os.path.join(ROOT, "checkpoints", "anymal_d_arm_stand_cpu", "model.pt")


def run(*args, cwd=ROOT):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def in_process(script: str, *args) -> tuple[int, str]:
    """``python <script> args`` through the scripts' own CLI boundary (``cfg.cli.run_cli``) in this process
    (the subprocess start costs ~10 s here): exit status and stderr."""
    import contextlib
    import io

    import play
    import train
    from cfg.cli import run_cli

    err = io.StringIO()
    with contextlib.redirect_stderr(err), pytest.raises(SystemExit) as exit_:
        run_cli({"train.py": train.main, "play.py": play.main}[script], list(args))
    return exit_.value.code, err.getvalue()


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    with open(SHIPPED, "rb") as f:
        (d / "model_3.pt").write_bytes(f.read()[:2000])  # a truncated checkpoint
    (d / "policy.onnx").write_text("not a model\n")
    return d


@pytest.mark.parametrize("case", ["resume_missing", "truncated", "other_task", "onnx_text", "bad_suite", "device_name",
                                  "device_cuda", "play_device", "log_root_file", "perturb", "run_missing",
                                  "onnx_missing", "damaged_teacher"])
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
        "onnx_text": (["play.py", "--onnx", str(bad_files / "policy.onnx"), "--out", str(tmp_path)],
                      f"{bad_files / 'policy.onnx'} is not an ONNX model onnxruntime can load (InvalidProtobuf"),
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
        "damaged_teacher": (["train.py", "--task", "anymal_d_arm_fixed", "--distill", "--teacher",
                             str(bad_files / "model_3.pt"), "--log_root", str(tmp_path)],
                            "model_3.pt is not a readable checkpoint"),
    }[case]
    code, err = in_process(*args)
    assert code == 2 and expected in err and "Traceback" not in err, err[-2000:]
    assert not os.listdir(tmp_path)  # nothing written


@pytest.mark.parametrize("args, expected", [
    (["train.py", "--task", "anymal_d_arm_fixed", "--resume", "no_such_run"], "no run 'no_such_run'"),
    (["play.py", "--eval", "circel"], "did you mean circle"),
    (["scripts/reachability.py", "--task", "anymal_d_arm_cpux"], "did you mean 'anymal_d_arm_cpu'")])
def test_the_scripts_exit_2_with_one_message_from_the_shell(args, expected):
    """The same boundary through the interpreter (the scripts' ``__main__``): status 2, no traceback."""
    result = run(*args)
    assert result.returncode == 2 and expected in result.stderr and "Traceback" not in result.stderr, result.stderr


def test_every_script_entry_point_goes_through_the_error_boundary():
    """Each ``scripts/*.py`` run as a program calls ``cfg.cli.run_cli`` (one-line errors, status 2, ``--debug``)."""
    scripts = sorted(pathlib.Path(ROOT, "scripts").glob("*.py"))
    assert len(scripts) >= 9
    for path in scripts:
        main_block = path.read_text().split('if __name__ == "__main__":')[-1]
        assert "run_cli(main)" in main_block, f"{path.name}: its __main__ does not call run_cli"


def test_debug_shows_the_traceback(bad_files):
    result = run("play.py", "--checkpoint", str(bad_files / "model_3.pt"), "--debug")
    assert result.returncode != 0 and "Traceback" in result.stderr and "CheckpointMismatch" in result.stderr


class CreatesAFile:
    """A crafted checkpoint's payload: unpickling this object creates the file ``path``."""

    def __init__(self, path) -> None:
        self.path = pathlib.Path(path)

    def __reduce__(self):
        return pathlib.Path.touch, (self.path,)


@pytest.mark.parametrize("args", [["play.py", "--checkpoint"], ["train.py", "--task", "anymal_d_arm_stand", "--resume"],
                                  ["train.py", "--task", "anymal_d_arm_stand", "--init"],
                                  ["train.py", "--task", "anymal_d_arm_stand", "--distill", "--teacher"]])
def test_a_crafted_checkpoint_runs_no_code(args, tmp_path):
    """A model.pt whose unpickling would run code (create a file) is refused as data: nothing runs, and the one
    line of the error names the file and why."""
    import torch

    shipped = torch.load(SHIPPED, weights_only=True)
    torch.save({**shipped, "infos": CreatesAFile(tmp_path / "control")}, tmp_path / "control.pt")
    torch.load(tmp_path / "control.pt", weights_only=False)  # the payload works where pickle code may run
    assert (tmp_path / "control").exists()
    crafted, ran = tmp_path / "model_0.pt", tmp_path / "ran"
    torch.save({**shipped, "infos": CreatesAFile(ran)}, crafted)
    code, err = in_process(*args, str(crafted), "--out" if args[0] == "play.py" else "--log_root", str(tmp_path / "out"))
    assert code == 2 and not ran.exists(), err[-2000:]
    assert err.splitlines()[0] == (f"error: {crafted} is not loaded: it holds a Python object (getattr), not only "
                                   "tensors and plain data, and rebuilding it could run code")


def test_a_torchscript_export_unpickles_no_python_objects(tmp_path):
    """``torch.jit.load`` (exports/policy.pt) reads the archive's pickles with TorchScript's own unpickler, which
    resolves TorchScript types only: an export whose pickles name a Python function is refused, nothing runs."""
    import zipfile

    import torch

    shipped, ran = os.path.join(ROOT, "checkpoints", "anymal_d_arm_stand_cpu", "exports", "policy.pt"), tmp_path / "ran"
    assert torch.jit.load(shipped)(torch.zeros(1, 187)).shape == (1, 18)
    crafted = tmp_path / "policy.pt"
    with zipfile.ZipFile(shipped) as src, zipfile.ZipFile(crafted, "w") as out:
        for name in src.namelist():
            replace = name.endswith(("/data.pkl", "/constants.pkl"))
            out.writestr(name, pickle.dumps(CreatesAFile(ran), protocol=2) if replace else src.read(name))
    with pytest.raises(RuntimeError, match="Unknown type name"):
        torch.jit.load(crafted)
    assert not ran.exists()


TINY = ["--num_envs", "4", "train.actor.hidden_dims=[32, 32]", "train.critic.hidden_dims=[32, 32]",
        "train.num_steps_per_env=8"]


def _tree(folder) -> dict[str, bytes]:
    """Every file under ``folder`` (relative path -> bytes)."""
    out = {}
    for root, _, files in os.walk(folder):
        for f in files:
            path = os.path.join(root, f)
            out[os.path.relpath(path, folder)] = open(path, "rb").read()
    return out


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory):
    """One finished 1-iteration run of the arm task (log root, run folder), trained once for these cases."""
    root = tmp_path_factory.mktemp("logs")
    first = run("train.py", "--task", "anymal_d_arm_fixed", "--log_root", str(root), "--max_iterations", "1", *TINY)
    assert first.returncode == 0, first.stderr[-2000:]
    (run_dir,) = (root / "anymal_d_arm_fixed").iterdir()
    return root, run_dir


@pytest.mark.parametrize("case", ["other_networks", "negative_iterations", "bad_device", "distill_on_policy_run"])
def test_a_failed_command_on_a_run_leaves_it_byte_identical(case, trained_run):
    """train.py on an existing run that fails: exit status 2, one message, no traceback, the folder unchanged."""
    tmp_path, run_dir = trained_run
    base = ["train.py", "--task", "anymal_d_arm_fixed", "--log_root", str(tmp_path)]
    before = _tree(run_dir)
    args, expected = {
        "other_networks": (["--resume", str(run_dir), "--num_envs", "4", "train.num_steps_per_env=8"], "hidden_dims"),
        "negative_iterations": (["--resume", str(run_dir), "--max_iterations", "-1", *TINY], "max_iterations must be >= 0"),
        "bad_device": (["--resume", str(run_dir), "--device", "gpu7", *TINY], "'gpu7' is not a torch device"),
        # a policy run resumed as a student
        "distill_on_policy_run": (["--resume", str(run_dir), "--distill", "--teacher", str(run_dir / "model_0.pt"),
                                   *TINY], "model_0.pt is a policy run's checkpoint: --resume goes on with that run"),
    }[case]
    code, err = in_process(*base, *args)
    assert code == 2 and expected in err and "Traceback" not in err, err[-2000:]
    assert _tree(run_dir) == before and len(os.listdir(tmp_path / "anymal_d_arm_fixed")) == 1


def test_a_run_folder_being_trained_is_refused(trained_run):
    """--resume of a folder whose lock another writer holds: status 2, one line naming the writer, before anything
    there is read or written."""
    from multicritic_ppo.runs import run_lock

    root, run_dir = trained_run
    before = _tree(run_dir)
    with run_lock(str(run_dir)):
        code, err = in_process("train.py", "--task", "anymal_d_arm_fixed", "--log_root", str(root), "--resume",
                               str(run_dir), *TINY)
    assert code == 2 and err.startswith(f"error: {run_dir} is being written by pid {os.getpid()} on "), err[-2000:]
    assert _tree(run_dir) == before
