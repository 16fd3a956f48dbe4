"""train.py and the sweep driver end to end on the CPU (tiny runs)."""

import os
import sys

import pytest
import yaml

import train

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


def test_train_resume_and_distill(tmp_path, capsys):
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
    # the resume names every setting that differs from the run's config (the new override, the iterations)
    out = capsys.readouterr().out
    assert "resuming with 2 setting(s) changed from config.yaml:" in out
    assert "env.terminations.min_base_height: 0.25 -> 0.3" in out and "train.max_iterations: 2 -> 1" in out
    # the resumed config (with its new override) is the one the run's latest checkpoints belong to
    import play

    assert train.run_config(run) == os.path.join(run, "config_resumed.yaml")
    assert play.load_config("anymal_d_arm_fixed", run, []).env.terminations.min_base_height == 0.3
    student = train.main(["--task", "anymal_d_arm_fixed", "--max_iterations", "1", "--log_root", str(tmp_path),
                          "--distill", "--teacher", run, "--run_name", "student", *TINY])
    assert os.path.exists(os.path.join(student, "exports", "policy.onnx"))
    cfg = yaml.safe_load(open(os.path.join(student, "config.yaml")))
    assert cfg["env"]["observations"]["noise"] and cfg["env"]["observations"]["clean_copy"]


def test_distill_without_teacher_is_an_error():
    with pytest.raises(SystemExit, match="--teacher"):
        train.main(["--task", "anymal_d_arm_fixed", "--distill"])


def test_sweep_grid_and_names(capsys):
    combos = sweep.grid(["rewards.loco.scale=1,5", "algorithm.multi_critic=true,false", "sim.num_envs=8",
                         "train.actor.hidden_dims=[64, 64]"])
    assert len(combos) == 4
    assert all("sim.num_envs=8" in c and "train.actor.hidden_dims=[64, 64]" in c for c in combos)
    assert {c[-2] for c in combos} == {"rewards.loco.scale=1", "rewards.loco.scale=5"}
    assert sweep.main(["--task", "anymal_d_arm", "--dry-run", "rewards.mani.scale=1,5", "--", "--num_envs", "8"]) == 0
    out = capsys.readouterr().out
    assert "[2/2]" in out and "--run_name sweep_mani-5" in out and "--num_envs 8" in out
