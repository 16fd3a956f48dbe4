"""scripts/study.py: a study's runs are trained once, resumed where they stopped, evaluated once, and summarised
as the mean and spread over seeds of the per-seed means."""

import gzip
import json
import math
import os
import shutil
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
import study  # noqa: E402

from cfg import ConfigError  # noqa: E402

STUDY = """
description: "a test study"
minutes: 1
seeds: [1, 2]
variants:
  multi: {task: anymal_d_arm_stand_cpu}
  single: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.multi_critic=false, "train.algorithm.group_weights={}"]}
evaluate: [--eval, linear, --starts, "2"]
metrics: [dr, ee_jerk]
"""


def rec(suite, dr, falls=0, jerk=None, state="standing", speed=0.1):
    return {"suite": suite, "state": state, "speed": speed, "dr": dr, "ee_jerk": jerk, "falls": falls}


def test_summary_is_the_spread_over_seeds_of_the_per_seed_means():
    """multi, linear: seed 1 has dr 0.01 and 0.03 (mean 0.02), seed 2 has 0.04 -> mean 0.03, sample sd
    sqrt((0.01^2 + 0.01^2) / 1) = 0.0141; one fall in three starts. The jerk is None in seed 1 (no window) and
    5.0 in seed 2: one seed's value, no spread. Another speed is another row; a suite a variant never ran gets
    no row."""
    cfg = study.StudyCfg(description="d", variants={"multi": study.VariantCfg("t")}, seeds=(1, 2), minutes=1.0,
                         evaluate=(), metrics=("dr", "ee_jerk"))
    records = {("multi", 1): [rec("linear", 0.01), rec("linear", 0.03, falls=1), rec("linear", 0.5, speed=0.05)],
               ("multi", 2): [rec("linear", 0.04, jerk=5.0)]}
    table = study.summary("s", cfg, records)
    rows = [line for line in table.splitlines() if line.startswith("| multi | linear")]
    assert rows == ["| multi | linear | standing | 0.05 | 0.5 (1) | n/a | 0/1 |",
                    "| multi | linear | standing | 0.1 | 0.03 +- 0.014 (2) | 5 (1) | 1/3 |"]
    assert study.mean_sd([0.02, 0.04]) == pytest.approx((0.03, math.sqrt(2e-4)))
    assert "circle" not in table
    table = study.summary("s", cfg, records, {("multi", 2): 347, ("multi", 1): 395})
    assert table.endswith("Iterations trained in 1 min, per seed:\n- multi: 395 (seed 1), 347 (seed 2)\n")


def test_a_run_far_below_its_variants_median_iterations_is_marked_short():
    """Against the median of the variant's other runs. multi: 420, 350, 140 iterations: seed 3 against median(420,
    350) = 385, 0.6 x 385 = 231 > 140: short; seed 2 against median(420, 140) = 280, 168 < 350; seed 1 against 245,
    147 < 420. single: 300 against 800 (480 > 300): short; 800 against 300 (180): not (each variant against its own
    runs). Two seeds at 350 and 211: 0.6 x 350 = 210 < 211: neither; a run alone in its variant: never."""
    iterations = {("multi", 1): 420, ("multi", 2): 350, ("multi", 3): 140, ("single", 1): 800, ("single", 2): 300}
    assert study.short_runs(iterations) == {("multi", 3), ("single", 2)}
    assert study.short_runs({("multi", 1): 350, ("multi", 2): 211}) == set()
    assert study.short_runs({("multi", 1): 350, ("multi", 2): 209}) == {("multi", 2)}
    assert study.short_runs({("multi", 1): 10}) == set()
    cfg = study.StudyCfg(description="d", variants={"multi": study.VariantCfg("t")}, seeds=(1, 2, 3), minutes=15.0,
                         evaluate=(), metrics=("dr",))
    table = study.summary("s", cfg, {("multi", 1): [rec("linear", 0.02)]}, iterations)
    assert "- multi: 420 (seed 1), 350 (seed 2), 140 (seed 3, **short**)" in table
    assert "not comparable" in table
    assert "not comparable" not in study.summary("s", cfg, {}, {("multi", 1): 420, ("multi", 2): 350})


def test_a_signal_stop_ends_the_study_and_an_error_does_not():
    assert study.stopped(study.EXIT_STOPPED) and study.stopped(130) and study.stopped(143) and study.stopped(-9)
    assert not study.stopped(0) and not study.stopped(1) and not study.stopped(2)


def test_a_dotted_metric_reads_one_foot_of_a_per_foot_record():
    walking = {"swing_ratio": {"LF": 0.9, "LH": 0.4}}
    assert study.metric_value(walking, "swing_ratio.LH") == 0.4
    assert study.metric_value({"swing_ratio": None}, "swing_ratio.LH") is None  # standing: no swing
    assert study.metric_value(walking, "swing_ratio.XX") is None


@pytest.fixture
def fake_tools(tmp_path, monkeypatch):
    """A study file in a temporary cfg/studies, train.py and play.py replaced by fakes that make the run folder
    and write metrics.json (train.py stops once with exit 75 when ``stop_once`` is set)."""
    studies = tmp_path / "studies"
    studies.mkdir()
    (studies / "demo.yaml").write_text(STUDY)
    monkeypatch.setattr(study, "STUDY_DIR", str(studies))
    calls, state = [], {"stop_once": False}

    def call(cmd):
        calls.append(cmd)
        if cmd[1].endswith("train.py"):
            if "--resume" not in cmd:
                root, name = cmd[cmd.index("--log_root") + 1], cmd[cmd.index("--run_name") + 1]
                folder = os.path.join(root, "anymal_d_arm_stand_cpu", f"2026-01-01_00-00-00_{name}")
                os.makedirs(folder)
                open(os.path.join(folder, "model_50.pt"), "w").close()
            if state["stop_once"]:
                state["stop_once"] = False
                return study.EXIT_STOPPED
            return 0
        out, ckpt = cmd[cmd.index("--out") + 1], cmd[cmd.index("--checkpoint") + 1]
        state.setdefault("evaluated", []).append(os.path.basename(ckpt))
        os.makedirs(out, exist_ok=True)
        seed = int(os.path.basename(os.path.dirname(ckpt)).rsplit("_s", 1)[1])
        with open(os.path.join(out, "metrics.json"), "w") as f:
            json.dump([rec("linear", 0.01 * seed)], f)
        return state.get("play_status", 0)

    monkeypatch.setattr(study, "call", call)
    return tmp_path, calls, state


def test_a_study_trains_each_run_once_and_resumes_a_stopped_one(fake_tools, capsys):
    tmp_path, calls, state = fake_tools
    root = str(tmp_path / "logs")
    state["stop_once"] = True
    assert study.main(["demo", "--log_root", root]) == study.EXIT_STOPPED  # the first run stopped: nothing more ran
    assert len(calls) == 1 and "--run_name" in calls[0]
    first = os.path.join(root, "anymal_d_arm_stand_cpu", "2026-01-01_00-00-00_multi_s1")
    assert json.load(open(os.path.join(first, "study_run.json")))["done"] is False
    calls.clear()
    assert study.main(["demo", "--log_root", root]) == 0
    train = [c for c in calls if c[1].endswith("train.py")]
    assert train[0][train[0].index("--resume") + 1] == first  # the stopped run goes on in its folder
    assert len(train) == 4 and sum("--run_name" in c for c in train) == 3
    assert "train.algorithm.multi_critic=false" in train[-1] and train[-1][train[-1].index("--seed") + 1] == "2"
    assert len(calls) == 8  # and each of the four is evaluated
    assert state["evaluated"] == ["model_50.pt"] * 4  # the run's newest checkpoint
    calls.clear()
    assert study.main(["demo", "--log_root", root]) == 0
    assert calls == []  # all trained and evaluated: nothing runs again
    summary = open(os.path.join(root, "demo.md")).read()
    assert "| single | linear | standing | 0.1 | 0.015 +- 0.0071 (2) | n/a | 0/2 |" in summary
    assert "- single: 51 (seed 1), 51 (seed 2)" in summary  # model_50.pt: 51 iterations
    # trained on: a newer checkpoint is evaluated again; a failed evaluation (the fake writes its metrics.json,
    # then exits 1) is not taken: the study exits 1, the marker still names the old checkpoint, and the summary
    # has multi's seed 1 alone (with seed 2's new metrics.json, dr 0.02, it would be 0.015 +- 0.0071 (2))
    folder = os.path.join(root, "anymal_d_arm_stand_cpu", "2026-01-01_00-00-00_multi_s2")
    os.rename(os.path.join(folder, "model_50.pt"), os.path.join(folder, "model_60.pt"))
    state["play_status"] = 1
    assert study.main(["demo", "--log_root", root]) == 1
    assert state["evaluated"][-1] == "model_60.pt"
    marker = json.load(open(os.path.join(folder, "eval_demo", "study_eval.json")))
    assert os.path.basename(marker["checkpoint"]) == "model_50.pt"
    summary = open(os.path.join(root, "demo.md")).read()
    assert "| multi | linear | standing | 0.1 | 0.01 (1) | n/a | 0/1 |" in summary


def test_a_run_name_taken_by_another_spec_is_an_error(fake_tools):
    tmp_path, _, _ = fake_tools
    root = str(tmp_path / "logs")
    folder = os.path.join(root, "anymal_d_arm_stand_cpu", "2026-01-01_00-00-00_multi_s1")
    os.makedirs(folder)
    open(os.path.join(folder, "model_50.pt"), "w").close()
    with pytest.raises(ConfigError, match="holds checkpoints but no study_run.json"):  # whose is it?
        study.main(["demo", "--log_root", root])
    with open(os.path.join(folder, "study_run.json"), "w") as f:
        json.dump({"task": "anymal_d_arm_stand_cpu", "overrides": ["env.rewards.mani.scale=5"], "seed": 1}, f)
    with pytest.raises(ConfigError, match="is the run 'multi_s1' of"):
        study.main(["demo", "--log_root", root])


def test_a_run_stopped_before_its_first_checkpoint_starts_again(fake_tools):
    tmp_path, calls, _ = fake_tools
    root = str(tmp_path / "logs")
    os.makedirs(os.path.join(root, "anymal_d_arm_stand_cpu", "2025-01-01_00-00-00_multi_s1"))  # no checkpoint
    assert study.main(["demo", "--log_root", root]) == 0
    assert "--run_name" in calls[0] and "--resume" not in calls[0]


def test_a_study_with_a_bad_override_fails_before_training(fake_tools):
    tmp_path, calls, _ = fake_tools
    (tmp_path / "studies" / "demo.yaml").write_text(STUDY.replace("multi_critic=false", "multi_critc=false"))
    with pytest.raises(ConfigError, match="variant 'single'"):
        study.main(["demo", "--log_root", str(tmp_path / "logs")])
    assert calls == []


def test_archive_keeps_what_a_fresh_clone_resumes_and_summarises_from(fake_tools, capsys):
    """The archived runs, copied back into an empty log root, need no training and no evaluation: the study
    finds each run done and evaluated and writes the same summary. Only the newest checkpoint, the configs,
    study_run.json, the events (gzipped) and the evaluations' metrics, markers and tables are kept."""
    tmp_path, calls, _ = fake_tools
    root, kept = str(tmp_path / "logs"), str(tmp_path / "kept")
    assert study.main(["demo", "--log_root", root]) == 0
    first = os.path.join(root, "anymal_d_arm_stand_cpu", "2026-01-01_00-00-00_multi_s1")
    for extra in ("model_0.pt", "config.yaml", "events.out.tfevents.1.vm.2.0", "eval_demo/linear_x.png"):
        with open(os.path.join(first, extra), "w") as f:
            f.write("x" * 100)
    summary = open(os.path.join(root, "demo.md")).read()
    calls.clear()
    assert study.main(["demo", "--log_root", root, "--archive", kept]) == 0 and calls == []
    archived = os.path.join(kept, "anymal_d_arm_stand_cpu", "2026-01-01_00-00-00_multi_s1")
    assert sorted(os.listdir(archived)) == ["config.yaml", "eval_demo", "events.out.tfevents.1.vm.2.0.gz",
                                            "model_50.pt", "study_run.json"]
    assert sorted(os.listdir(os.path.join(archived, "eval_demo"))) == ["metrics.json", "study_eval.json"]
    assert gzip.open(os.path.join(archived, "events.out.tfevents.1.vm.2.0.gz")).read() == b"x" * 100
    assert study.main(["demo", "--log_root", root, "--archive", kept]) == 0  # again: replaced whole
    assert sorted(os.listdir(os.path.join(kept, "anymal_d_arm_stand_cpu"))) == sorted(
        os.listdir(os.path.join(root, "anymal_d_arm_stand_cpu")))
    shutil.rmtree(root)  # a fresh clone: the archive copied back where the runs were
    shutil.copytree(kept, root)
    os.remove(os.path.join(root, "demo.md"))
    calls.clear()
    assert study.main(["demo", "--log_root", root]) == 0
    assert calls == [] and open(os.path.join(root, "demo.md")).read() == summary
