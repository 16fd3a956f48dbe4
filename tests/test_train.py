"""train.py and the sweep driver end to end on the CPU (tiny runs)."""

import json
import os
import sys
import time

import pytest
import yaml

import train
from multicritic_ppo import runs

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
import sweep  # noqa: E402

TINY = ["--num_envs", "4", "train.actor.hidden_dims=[32, 32]", "train.critic.hidden_dims=[32, 32]",
        "train.num_steps_per_env=8"]


def test_print_config_applies_overrides(capsys):
    train.main(["--task", "anymal_d_arm", "--print-config", "--num_envs", "7", "rewards.loco.scale=5"])
    cfg = yaml.safe_load(capsys.readouterr().out)
    assert cfg["env"]["sim"]["num_envs"] == 7 and cfg["env"]["rewards"]["loco"]["scale"] == 5.0
    assert cfg["train"]["algorithm"]["learning_rate"] == 3e-4 and cfg["train"]["num_steps_per_env"] == 24


def test_bad_task_and_key_exit_with_a_clear_message():
    with pytest.raises(SystemExit, match="anymal_d_arm_stand"):
        train.main(["--task", "anymal_d_arm_stnd", "--print-config"])
    with pytest.raises(SystemExit, match="did you mean 'learning_rate'"):
        train.main(["--task", "anymal_d_arm", "--print-config", "algorithm.learning_rat=1.0"])
    with pytest.raises(SystemExit, match=r"env.sim.decimation must be >= 1, got 0; env.sim.episode_length_s must be > 0"):
        train.main(["--task", "anymal_d_arm", "--print-config", "env.sim.decimation=0", "env.sim.episode_length_s=0"])


def test_second_robot_trains_exports_and_deploys(tmp_path):
    """The second robot (a 5-DoF arm, 17 joints: robots/quadruped_arm5.py + cfg/quadruped_arm5_stand.yaml) goes
    through train.py and the torch-free controller with no code of its own."""
    import mujoco
    import numpy as np

    import robots
    from deploy.controller import Controller

    run = train.main(["--task", "quadruped_arm5_stand", "--max_iterations", "2", "--log_root", str(tmp_path), *TINY])
    assert {"model_0.pt", "model_1.pt"} <= set(os.listdir(run))
    r = robots.QUADRUPED_ARM5
    model = mujoco.MjModel.from_xml_path(r.xml_path)
    ctrl = Controller(os.path.join(run, "exports", "policy.onnx"), model)
    assert ctrl.card.input_dim == 148 + 32  # policy: 4 x 17 history + 3 + 3 + 3 + 3 x 17 + 20 commands
    data = mujoco.MjData(model)
    data.qpos[:7] = [0, 0, r.spawn_base_height, 1, 0, 0, 0]
    data.qpos[7:] = r.default_joint_pos
    mujoco.mj_forward(model, data)
    ctrl.reset_state(data)
    targets = ctrl.act(data)
    lo, hi = np.array(r.joint_limits).T
    assert targets.shape == (17,) and np.isfinite(targets).all() and (targets >= lo).all() and (targets <= hi).all()


def test_a_broken_task_file_breaks_only_its_own_task(tmp_path, monkeypatch, capsys):
    """The task files with one that is not valid YAML beside them: every other task trains as before, the broken
    one is a one-line error naming its file and line."""
    import glob
    import shutil

    import envs.tasks
    from cfg import CFG_DIR, TaskRegistry

    for path in glob.glob(os.path.join(CFG_DIR, "*.yaml")):
        shutil.copy(path, tmp_path)
    (tmp_path / "broken.yaml").write_text("task: {gym_id: Broken-v0, description: x}\nbase: base.yaml\nenv:\n"
                                          "  sim: {num_envs: 8\n")
    monkeypatch.setattr(envs.tasks, "TASKS", TaskRegistry.discover(str(tmp_path)))
    with pytest.raises(SystemExit) as err:
        train.main(["--task", "broken", "--print-config"])
    assert err.value.code.startswith(f"error: {tmp_path / 'broken.yaml'}, line 5, column 1: not valid YAML (")
    assert "\n" not in err.value.code
    train.main(["--task", "anymal_d_arm_stand", "--print-config", "--num_envs", "7"])
    assert yaml.safe_load(capsys.readouterr().out)["env"]["sim"]["num_envs"] == 7


def test_train_resume_and_distill(tmp_path, capsys):
    import onnxruntime as ort

    from deploy.controller import Card
    from multicritic_ppo.runner import curriculum_iteration, read_checkpoint

    run = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "2", "--log_root", str(tmp_path),
                      "--run_name", "teacher", *TINY])
    assert os.path.basename(run).endswith("_teacher") and os.path.dirname(run) == str(tmp_path / "anymal_d_arm_fixed")
    files = os.listdir(run)
    assert {"config.yaml", "model_0.pt", "model_1.pt"} <= set(files)
    assert any(f.startswith("events.out.tfevents") for f in files)
    assert sorted(os.listdir(os.path.join(run, "exports"))) == ["policy.onnx", "policy.pt"]
    saved = yaml.safe_load(open(os.path.join(run, "config.yaml")))
    assert saved["env"]["sim"]["num_envs"] == 4
    again = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                        "--resume", os.path.basename(run), *TINY, "env.terminations.min_base_height=0.3"])
    assert again == run and os.path.exists(os.path.join(run, "model_2.pt"))
    # the resume names every setting that differs from the run's config; the iterations of this invocation apart
    out = capsys.readouterr().out
    assert "resuming with 1 setting(s) changed from config.yaml:\n  env.terminations.min_base_height: 0.25 -> 0.3" in out
    assert "this invocation: train.max_iterations: 2 -> 1" in out
    # the resumed config (with its new override) is the one the run's latest checkpoints belong to
    import play
    from evaluation import checkpoint_info, load_config

    assert runs.run_config(run) == os.path.join(run, "config_resumed.yaml")
    assert load_config("anymal_d_arm_fixed", run, []).env.terminations.min_base_height == 0.3
    # ... and is kept as that sitting's own (it trained iteration 2 on); the first sitting's checkpoints keep theirs
    assert open(os.path.join(run, "config_resumed_2.yaml")).read() == open(runs.run_config(run)).read()
    first = load_config("anymal_d_arm_fixed", run, [], os.path.join(run, "model_1.pt"))
    assert first.env.terminations.min_base_height == 0.25
    # the student's curricula go on from the teacher's 3 iterations: with the frame switch at 3, its one iteration
    # is at iteration 4 (control frame) and its ONNX says so; counted from 0 it would be at 1 (base frame)
    student = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                          "--distill", "--teacher", run, "--run_name", "student", *TINY,
                          "curriculum.switch_iteration=3"])
    assert os.path.exists(os.path.join(student, "exports", "policy.onnx"))
    cfg = yaml.safe_load(open(os.path.join(student, "config.yaml")))
    assert cfg["env"]["observations"]["noise"] and cfg["env"]["observations"]["clean_copy"]
    saved = read_checkpoint(os.path.join(student, "model_0.pt"))
    assert (saved["iterations"], saved["curriculum_offset"], curriculum_iteration(saved)) == (1, 3, 4)
    assert checkpoint_info(os.path.join(student, "model_0.pt")) == ("anymal_d_arm_fixed", 4, "distillation")
    # a student resumes as a student: without --distill it is refused, in one line, before anything is written
    before = sorted(os.listdir(student))
    with pytest.raises(SystemExit, match="is a student's checkpoint: resume it with --distill --teacher"):
        train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                    "--resume", student, *TINY])
    assert sorted(os.listdir(student)) == before
    card = Card.from_session(ort.InferenceSession(os.path.join(student, "exports", "policy.onnx")))
    assert card.use_control_frame and card.obs_groups == ["policy"]
    # play.py evaluates a student checkpoint (its policy observations only, with its training noise)
    play.main(["--run", student, "--eval", "linear", "--max-duration", "7.1", "--out", str(tmp_path / "eval"),
               "--no-progress", "--starts", "1", "--no-robustness"])
    assert len(json.load(open(tmp_path / "eval" / "metrics.json"))) == 6
    assert "iteration 1, curricula at 4 = its teacher's 3 + its own" in capsys.readouterr().out


def test_wall_time_budget_stops_saves_and_counts_every_sitting(tmp_path, capsys):
    import torch

    # a budget far below one iteration's time: the run stops, saved, after its first iteration
    run = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "5", "--max_minutes", "1e-9",
                      "--log_root", str(tmp_path), *TINY])
    assert "wall-time budget of 0.0 min reached after 1 iterations" in capsys.readouterr().out
    first = torch.load(os.path.join(run, "model_0.pt"), weights_only=True)
    assert first["iterations"] == 1 and first["wall_s"] > 0 and not os.path.exists(os.path.join(run, "model_1.pt"))
    assert os.path.exists(os.path.join(run, "exports", "policy.onnx"))
    # resumed with the budget spent: nothing trains, nothing new is saved
    train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "5", "--max_minutes", "1e-9",
                "--log_root", str(tmp_path), "--resume", run, *TINY])
    assert "nothing to do" in capsys.readouterr().out and not os.path.exists(os.path.join(run, "model_1.pt"))
    # resumed without a budget: the second sitting's time adds to the first's (made 1000 s to tell them apart)
    torch.save({**first, "wall_s": 1000.0}, os.path.join(run, "model_0.pt"))
    started = time.monotonic()
    train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                "--resume", run, *TINY])
    second = torch.load(os.path.join(run, "model_1.pt"), weights_only=True)
    assert second["iterations"] == 2 and 1000.0 < second["wall_s"] < 1000.0 + (time.monotonic() - started)


def test_a_wall_time_budget_must_be_positive():
    with pytest.raises(SystemExit, match="max_minutes must be > 0"):
        train.main(["--task", "anymal_d_arm_fixed", "--print-config", "--max_minutes", "0"])


def test_distill_without_teacher_is_an_error():
    with pytest.raises(SystemExit, match="--teacher"):
        train.main(["--task", "anymal_d_arm_fixed", "--distill"])


def both(flag: str, override: str, setting: str) -> str:
    return f"{flag} and the override {override} both set {setting}: give one of them"


@pytest.mark.parametrize("args, expected", [
    (["--teacher", "run"], "--teacher is the teacher of --distill: add --distill to distil a student from it, or "
                           "leave it out"),
    (["--num_envs", "8", "env.sim.num_envs=16"], both("--num_envs 8", "env.sim.num_envs=16", "env.sim.num_envs")),
    (["--num_envs", "8", "sim.num_envs=8"], both("--num_envs 8", "sim.num_envs=8", "env.sim.num_envs")),
    (["--seed", "1", "seed=2"], both("--seed 1", "seed=2", "train.seed")),
    (["--seed", "1", "env.sim.seed=2"], both("--seed 1", "env.sim.seed=2", "env.sim.seed")),
    (["--max_iterations", "3", "max_iterations=4"], both("--max_iterations 3", "max_iterations=4",
                                                         "train.max_iterations")),
    (["--max_minutes", "1.5", "train.max_minutes=2"], both("--max_minutes 1.5", "train.max_minutes=2",
                                                           "train.max_minutes")),
    (["--device", "cpu", "train.device=cuda"], both("--device cpu", "train.device=cuda", "train.device")),
    (["--backend", "mujoco", "sim.backend=warp"], both("--backend mujoco", "sim.backend=warp", "env.sim.backend")),
    (["--init", "a", "init_checkpoint=b"], both("--init a", "init_checkpoint=b", "train.init_checkpoint")),
    (["--distill", "--teacher", "t", "observations.noise=false"], both("--distill", "observations.noise=false",
                                                                       "env.observations.noise")),
])
def test_a_flag_that_would_be_ignored_or_drop_an_override_is_an_error(args, expected):
    with pytest.raises(SystemExit) as err:
        train.main(["--task", "anymal_d_arm_fixed", "--print-config", *args])
    assert err.value.code == expected


def test_flags_and_overrides_of_other_settings_combine(capsys):
    train.main(["--task", "anymal_d_arm_fixed", "--print-config", "--seed", "3", "--num_envs", "5",
                "sim.decimation=8", "algorithm.learning_rate=0.001"])
    cfg = yaml.safe_load(capsys.readouterr().out)
    assert (cfg["train"]["seed"], cfg["env"]["sim"]["seed"], cfg["env"]["sim"]["num_envs"]) == (3, 3, 5)
    assert cfg["env"]["sim"]["decimation"] == 8 and cfg["train"]["algorithm"]["learning_rate"] == 0.001


def test_sweep_grid_and_names(capsys):
    combos = sweep.grid(["rewards.loco.scale=1,5", "algorithm.multi_critic=true,false", "sim.num_envs=8",
                         "train.actor.hidden_dims=[64, 64]"])
    assert len(combos) == 4
    assert all("sim.num_envs=8" in c and "train.actor.hidden_dims=[64, 64]" in c for c in combos)
    assert {c[-2] for c in combos} == {"rewards.loco.scale=1", "rewards.loco.scale=5"}
    assert sweep.main(["--task", "anymal_d_arm", "--dry-run", "rewards.mani.scale=1,5", "--", "--num_envs", "8"]) == 0
    out = capsys.readouterr().out
    assert "[2/2]" in out and "--run_name sweep_mani-5" in out and "--num_envs 8" in out


def snapshot(folder) -> dict[str, bytes]:
    return {f: open(os.path.join(folder, f), "rb").read() for f in sorted(os.listdir(folder))
            if os.path.isfile(os.path.join(folder, f))}


def test_failed_resume_leaves_the_run_folder_byte_identical(tmp_path):
    from multicritic_ppo import CheckpointMismatch

    run = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path), *TINY])
    before = snapshot(run)
    with pytest.raises(CheckpointMismatch, match="hidden_dims"):  # a forgotten override: other networks
        train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                    "--resume", run, "--num_envs", "4", "train.num_steps_per_env=8"])
    assert snapshot(run) == before and "config_resumed.yaml" not in before


def test_resume_skips_a_damaged_latest_checkpoint_and_says_so(tmp_path, capsys):
    run = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "2", "--log_root", str(tmp_path), *TINY])
    latest = os.path.join(run, "model_1.pt")
    with open(latest, "r+b") as f:
        f.truncate(1000)
    train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                "--resume", run, *TINY])
    out = capsys.readouterr().out
    assert "model_1.pt is not a readable checkpoint" in out and f"resumed {os.path.join(run, 'model_0.pt')}" in out
    import torch

    assert torch.load(latest, weights_only=True)["iterations"] == 2  # iteration 1 trained again, saved whole


def test_bad_iterations_is_an_error_and_writes_nothing(tmp_path):
    with pytest.raises(SystemExit, match="max_iterations must be >= 0"):
        train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "-1", "--log_root", str(tmp_path), *TINY])
    assert not os.path.exists(tmp_path / "anymal_d_arm_fixed")


def test_run_folders_started_in_the_same_second_are_distinct(tmp_path, monkeypatch):
    import datetime

    class Frozen(datetime.datetime):
        @classmethod
        def now(cls, tz=None):
            return cls(2026, 12, 16, 1, 2, 3)

    monkeypatch.setattr(runs.datetime, "datetime", Frozen)
    paths = [runs.new_run_dir(str(tmp_path), "task", "x") for _ in range(3)]
    assert [os.path.basename(p) for p in paths] == ["2026-12-16_01-02-03_x", "2026-12-16_01-02-03_x-1",
                                                     "2026-12-16_01-02-03_x-2"]


def test_sigterm_saves_the_last_iteration_and_the_exports(tmp_path):
    """A plain kill during training: exit status 75 (stopped, saved), the last completed iteration saved, the
    exports written, the lock released. While it trained, a --resume of its folder was refused, naming it."""
    import signal
    import subprocess
    import time

    cmd = [sys.executable, train.__file__, "--task", "anymal_d_arm_fixed", "--max_iterations", "10000",
           "--log_root", str(tmp_path), *TINY, "train.save_interval=100000"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    folder = tmp_path / "anymal_d_arm_fixed"
    deadline = time.time() + 240
    while time.time() < deadline and not list(folder.glob("*/model_0.pt")):  # model_0 is saved after iteration 0
        time.sleep(0.2)
    (run,) = folder.iterdir()
    with pytest.raises(runs.RunLocked, match=f"{run} is being written by pid {proc.pid} on "):
        train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                    "--resume", str(run), *TINY])
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=240)
    assert proc.returncode == train.EXIT_STOPPED == 75, out[-2000:]
    saved = sorted(run.glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))
    assert "interrupted: saved" in out and "stopped by SIGTERM, saved: exit status 75" in out
    assert not (run / runs.LOCK_FILE).exists()
    import torch

    last = torch.load(saved[-1], weights_only=True)  # the last completed iteration, loadable
    assert last["iterations"] == int(saved[-1].stem.split("_")[1]) + 1
    assert sorted(os.listdir(run / "exports")) == ["policy.onnx", "policy.pt"]
    assert not list(run.glob("*.tmp"))


def test_kill_9_loses_at_most_the_iteration_in_progress_and_no_file_is_corrupt(tmp_path, capsys):
    """save_interval 1, SIGKILL in the middle of training: every checkpoint left loads whole, the newest holds
    the last completed iteration (or the one before, if the kill came during its save), and a resume goes on
    from it, taking over the dead run's lock and removing the temporary file a kill during a save leaves."""
    import re
    import signal
    import subprocess
    import time

    from multicritic_ppo.runner import completed_iterations, read_checkpoint

    log = tmp_path / "out.txt"
    cmd = [sys.executable, train.__file__, "--task", "anymal_d_arm_fixed", "--max_iterations", "10000",
           "--log_root", str(tmp_path), *TINY, "train.save_interval=1"]
    with open(log, "w") as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env={**os.environ, "PYTHONUNBUFFERED": "1"})
        folder = tmp_path / "anymal_d_arm_fixed"
        deadline = time.time() + 240
        while time.time() < deadline and not list(folder.glob("*/model_3.pt")):
            time.sleep(0.05)
        time.sleep(0.37)  # into a later iteration
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
    (run,) = folder.iterdir()
    printed = [int(m) for m in re.findall(r"Learning iteration (\d+)/", log.read_text())]
    saved = {int(p.stem.split("_")[1]): completed_iterations(read_checkpoint(str(p))) for p in run.glob("model_*.pt")}
    newest = max(saved)
    assert all(count == it + 1 for it, count in saved.items())  # every file whole, loadable, consistent
    assert printed and max(printed) - 1 <= newest <= max(printed)  # at most the iteration in progress lost
    # what a kill during a save leaves (the kill above rarely lands in one): a half-written temp file
    stale = run / f".model_{newest + 1}.pt.a1b2c3.tmp"
    stale.write_bytes(b"PK\x03\x04 half a checkpoint")
    assert (run / runs.LOCK_FILE).exists()  # the killed writer could not remove it
    capsys.readouterr()
    resumed = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                          "--resume", str(run), *TINY, "train.save_interval=1"])
    assert f"taking over the lock of pid {proc.pid} on " in capsys.readouterr().out
    assert completed_iterations(read_checkpoint(os.path.join(resumed, f"model_{newest + 1}.pt"))) == newest + 2
    assert not stale.exists() and not list(run.glob(".*.tmp")) and not (run / runs.LOCK_FILE).exists()


def signal_self_at(monkeypatch, iteration: int) -> None:
    """SIGTERM to this process from the runner's callback after the given iteration's update (as a kill then)."""
    import signal

    from multicritic_ppo import Runner

    after = Runner._after_iteration

    def then_signal(runner, it, *rest):
        after(runner, it, *rest)
        if it == iteration:
            os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(Runner, "_after_iteration", staticmethod(then_signal))


def test_a_signal_stops_training_saved_with_its_own_exit_status(tmp_path, monkeypatch, capsys):
    """SIGTERM during iteration 1 of 5: status 75, not 0; iterations 0 and 1 saved, the exports written."""
    from multicritic_ppo.runner import read_checkpoint

    signal_self_at(monkeypatch, 1)
    with pytest.raises(SystemExit) as stopped:
        train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "5", "--log_root", str(tmp_path), *TINY,
                    "train.save_interval=100000"])
    assert stopped.value.code == train.EXIT_STOPPED
    (run,) = (tmp_path / "anymal_d_arm_fixed").iterdir()
    assert read_checkpoint(str(run / "model_1.pt"))["iterations"] == 2 and not (run / "model_4.pt").exists()
    assert sorted(os.listdir(run / "exports")) == ["policy.onnx", "policy.pt"] and not (run / runs.LOCK_FILE).exists()
    assert "stopped by SIGTERM, saved: exit status 75" in capsys.readouterr().out


def test_a_second_signal_during_the_export_leaves_no_partial_file(tmp_path, monkeypatch, capsys):
    """SIGTERM in training, and again while the ONNX export is being written: status 143 at once, the checkpoint
    saved, the export's temporary file removed (no policy.onnx, no .tmp), the lock released."""
    import signal

    import torch.onnx

    from multicritic_ppo.runner import read_checkpoint

    signal_self_at(monkeypatch, 0)
    export = torch.onnx.export

    def export_then_signal(*args, **kwargs):
        export(*args, **kwargs)
        assert os.path.getsize(args[2]) > 0  # the temporary file is written: a signal now used to leave it
        os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(torch.onnx, "export", export_then_signal)
    with pytest.raises(SystemExit) as stopped:
        train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "5", "--log_root", str(tmp_path), *TINY])
    assert stopped.value.code == 128 + signal.SIGTERM == 143
    (run,) = (tmp_path / "anymal_d_arm_fixed").iterdir()
    assert read_checkpoint(str(run / "model_0.pt"))["iterations"] == 1
    assert os.listdir(run / "exports") == [] and not (run / runs.LOCK_FILE).exists()
    assert "SIGTERM: stopping now, exit status 143" in capsys.readouterr().err


def test_init_warm_starts_another_tasks_run_and_refuses_other_networks(tmp_path, capsys):
    """``--init``: a new run of another task starts from the checkpoint's actor (its exported policy is the
    checkpoint's, iteration count fresh, recorded in config.yaml); other networks are refused, naming what
    differs, before any folder is written."""
    import torch

    from multicritic_ppo import CheckpointMismatch

    stand = train.main(["--task", "anymal_d_arm_stand", "--max_iterations", "1", "--log_root", str(tmp_path), *TINY])
    walk = train.main(["--task", "anymal_d_arm", "--max_iterations", "0", "--log_root", str(tmp_path),
                       "--init", stand, *TINY])
    assert f"warm start: actor and critics of {os.path.join(stand, 'model_0.pt')}" in capsys.readouterr().out
    obs = torch.randn(5, 187)  # the actor reads policy + privileged
    a, b = (torch.jit.load(os.path.join(run, "exports", "policy.pt")) for run in (stand, walk))
    torch.testing.assert_close(a(obs), b(obs))
    assert yaml.safe_load(open(os.path.join(walk, "config.yaml")))["train"]["init_checkpoint"] == stand
    assert not any(f.startswith("model_") for f in os.listdir(walk))  # no iteration of its own yet
    with pytest.raises(CheckpointMismatch, match="hidden_dims"):
        train.main(["--task", "anymal_d_arm", "--max_iterations", "1", "--log_root", str(tmp_path), "--init", stand,
                    "--num_envs", "4", "train.num_steps_per_env=8"])
    assert os.listdir(tmp_path / "anymal_d_arm") == [os.path.basename(walk)]
    # init_action_std: the checkpoint's networks with every action's std set anew
    from envs.tasks import load_task

    cfg = load_task("anymal_d_arm", ["env.sim.num_envs=4", *TINY[2:]])
    from training import build_runner

    runner = build_runner(train.parse_args(["--task", "anymal_d_arm"]), cfg, None)
    runner.warm_start(os.path.join(stand, "model_0.pt"), action_std=0.7)
    saved = torch.load(os.path.join(stand, "model_0.pt"), weights_only=True)["actor_state_dict"]
    torch.testing.assert_close(runner.alg.actor.mlp[0].weight, saved["mlp.0.weight"])
    assert torch.all(runner.alg.actor.distribution.std_param == 0.7) and not torch.all(saved["distribution.std_param"] == 0.7)
    with pytest.raises(ValueError, match="init_action_std must be > 0"):
        runner.warm_start(os.path.join(stand, "model_0.pt"), action_std=0.0)


STAGES = "stages=[{name: louder, start_iteration: 2, overrides: {env.rewards.mani.scale: 5.0}}]"


def test_a_stage_rebuilds_the_run_with_its_settings_at_its_first_iteration(tmp_path, capsys):
    """Iterations 0-1 train with the file's mani scale 1, 2-3 with the stage's 5, in one invocation; the stage's
    sitting config is what the checkpoints from 2 on are read with; a command-line override still wins."""
    from evaluation import load_config

    run = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "4", "--log_root", str(tmp_path), *TINY,
                      STAGES])
    assert "stage 'louder' from iteration 2: rebuilding the env, resuming" in capsys.readouterr().out
    assert {"model_1.pt", "model_3.pt", "config_resumed_2.yaml"} <= set(os.listdir(run))
    scale = lambda ckpt: load_config("anymal_d_arm_fixed", run, [], os.path.join(run, ckpt)).env.rewards["mani"].scale  # noqa: E731
    assert (scale("model_1.pt"), scale("model_3.pt")) == (1.0, 5.0)
    assert yaml.safe_load(open(os.path.join(run, "config.yaml")))["env"]["rewards"]["mani"]["scale"] == 1.0


def test_a_resume_inside_a_stage_takes_its_settings_and_the_command_line_wins(tmp_path, capsys):
    from envs.tasks import load_task

    run = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "3", "--log_root", str(tmp_path), *TINY,
                      STAGES, "train.save_interval=1"])
    assert load_task("anymal_d_arm_fixed", [STAGES], iteration=1).env.rewards["mani"].scale == 1.0
    assert load_task("anymal_d_arm_fixed", [STAGES], iteration=2).env.rewards["mani"].scale == 5.0
    assert load_task("anymal_d_arm_fixed", [STAGES, "rewards.mani.scale=2"], iteration=9).env.rewards["mani"].scale == 2.0
    os.remove(os.path.join(run, "model_2.pt"))  # back to the end of the first stage
    capsys.readouterr()
    train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                "--resume", run, *TINY, STAGES])
    assert "env.rewards.mani.scale: 1.0 -> 5.0" in capsys.readouterr().out  # the stage, named in the resume report


def test_a_student_learns_on_its_teachers_stage_and_its_own_distillation_stages(tmp_path, capsys):
    """The teacher ends in the stage 'louder' (mani scale 5 from iteration 2, 3 iterations); the student (two
    iterations) takes that stage for its whole run, not the file's scale 1 nor a later stage of the teacher's
    ('later', from 4: the student's curriculum iterations are 3 and 4), and its own distillation stage 'quiet'
    (learning rate 2e-4) from its own iteration 1, by a rebuild in the same invocation."""
    from evaluation import load_config

    stages = ("stages=[{name: louder, start_iteration: 2, overrides: {env.rewards.mani.scale: 5.0}}, "
              "{name: later, start_iteration: 4, overrides: {env.rewards.mani.scale: 7.0}}]")
    quiet = "distillation_stages=[{name: quiet, start_iteration: 1, overrides: {train.distillation.learning_rate: 2.0e-4}}]"
    teacher = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "3", "--log_root", str(tmp_path),
                          "--run_name", "teacher", *TINY, stages.replace("4,", "9,")])
    student = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "2", "--log_root", str(tmp_path),
                          "--distill", "--teacher", teacher, "--run_name", "student", *TINY, stages, quiet])
    assert "stage 'louder + quiet' from iteration 1: rebuilding the env" in capsys.readouterr().out
    def settings(ckpt):
        cfg = load_config("anymal_d_arm_fixed", student, [], os.path.join(student, ckpt))
        return cfg.env.rewards["mani"].scale, cfg.train.distillation.learning_rate

    lr = settings("model_0.pt")[1]
    assert lr != 2.0e-4 and (settings("model_0.pt"), settings("model_1.pt")) == ((5.0, lr), (5.0, 2.0e-4))
    # the teacher trains on (4 iterations): the resumed student keeps the teacher iteration it started from
    train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path), "--resume",
                teacher, *TINY, stages.replace("4,", "9,")])
    capsys.readouterr()
    train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path), "--distill",
                "--teacher", teacher, "--resume", student, *TINY, stages, quiet])
    assert "warning: the teacher has 4 iterations now, this student started from its 3" in capsys.readouterr().out
    from multicritic_ppo.runner import read_checkpoint

    assert read_checkpoint(os.path.join(student, "model_2.pt"))["curriculum_offset"] == 3
    # --print-config of a student prints its first iteration's config
    train.main(["--task", "anymal_d_arm_fixed", "--print-config", "--distill", "--teacher", teacher, stages,
                quiet.replace("1,", "0,")])
    printed = yaml.safe_load(capsys.readouterr().out)
    assert (printed["env"]["rewards"]["mani"]["scale"], printed["train"]["distillation"]["learning_rate"]) == (5.0, 2.0e-4)


def test_stages_must_start_after_iteration_0_in_order():
    with pytest.raises(SystemExit, match="start_iteration must be >= 1"):
        train.main(["--task", "anymal_d_arm_fixed", "--print-config",
                    "stages=[{name: a, start_iteration: 0, overrides: {}}]"])
    with pytest.raises(SystemExit, match=r"stages must start at increasing iterations, got \[5, 3\]"):
        train.main(["--task", "anymal_d_arm_fixed", "--print-config", "stages=[{name: a, start_iteration: 5}, "
                    "{name: b, start_iteration: 3}]"])
    with pytest.raises(SystemExit, match="distillation_stages: stage 'a': start_iteration must be >= 0"):
        train.main(["--task", "anymal_d_arm_fixed", "--print-config",
                    "distillation_stages=[{name: a, start_iteration: -1}]"])
