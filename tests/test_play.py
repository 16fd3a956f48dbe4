"""play.py end to end on a randomly initialised policy: every suite, exports, video, deployment loop."""

import json
import os

import pytest
import torch

import envs
import play
from cfg import load_task
from envs.eval import SUITES
from multicritic_ppo import Runner, to_rsl_rl

SMALL = ["train.actor.hidden_dims=[32, 32]", "train.critic.hidden_dims=[32, 32]"]


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    """A randomly initialised stand policy saved as a run folder (config.yaml + model_0.pt)."""
    run = tmp_path_factory.mktemp("run")
    cfg = load_task("anymal_d_arm_stand", ["env.sim.num_envs=2", *SMALL])
    runner = Runner(envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env)), to_rsl_rl(cfg.train), log_dir=None,
                    meta={"task": "anymal_d_arm_stand", "mode": "rl"})
    runner.save(str(run / "model_0.pt"))
    from train import write_config
    write_config(str(run), cfg)
    return run


def test_every_suite_writes_json_table_and_plots(checkpoint, tmp_path):
    out = tmp_path / "eval"
    play.main(["--run", str(checkpoint), "--eval", "all", "--states", "standing,walking", "--max-duration", "7.5",
               "--out", str(out), "--no-progress"])
    recs = json.load(open(out / "metrics.json"))
    assert {r["suite"] for r in recs} == set(SUITES)
    keys = {"suite", "state", "speed", "dr", "dtheta", "dr_dot", "dtheta_dot", "dr_rmse", "dtheta_rmse", "falls",
            "duration_s"}
    assert all(keys <= set(r) for r in recs)
    assert {r["state"] for r in recs} == {"standing", "walking"}
    table = open(out / "tables.md").read()
    assert "| Linear | standing | 0.05 |" in table and "| Workspace sweep | walking |" in table
    pngs = [f for f in os.listdir(out) if f.endswith(".png")]
    assert len(pngs) >= len(recs) and "gait_transfer_walking_0.2_feet.png" in pngs


def test_export_and_deployment_loop(checkpoint, tmp_path):
    play.main(["--run", str(checkpoint), "--export", "onnx,jit", "--out", str(tmp_path), "--no-progress"])
    onnx = tmp_path / "exports" / "policy.onnx"
    assert onnx.exists() and (tmp_path / "exports" / "policy.pt").exists()
    play.main(["--onnx", str(onnx), "--eval", "linear", "--max-duration", "1.0", "--out", str(tmp_path / "s2s")])
    res = json.load(open(tmp_path / "s2s" / "sim_to_sim.json"))
    assert list(res) == ["400 Hz newton", "1000 Hz newton"] and len(res["400 Hz newton"]) == 6


def test_video_is_written(checkpoint, tmp_path):
    video = tmp_path / "run.mp4"
    play.main(["--run", str(checkpoint), "--eval", "linear", "--max-duration", "0.6", "--video", str(video),
               "--out", str(tmp_path / "e"), "--no-progress"])
    import imageio.v2 as imageio
    frames = imageio.get_reader(str(video)).count_frames()
    assert video.stat().st_size > 1000 and frames >= 10


def test_viewer_without_display_says_so(checkpoint, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    play.main(["--run", str(checkpoint), "--viewer", "--no-progress"])
    assert "needs a display" in capsys.readouterr().out


def test_missing_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        play.main(["--run", str(tmp_path)])


def test_shipped_default_policy_evaluates_and_its_onnx_matches(tmp_path):
    """`python play.py` with no arguments: the shipped checkpoint fits its task; its ONNX file is that policy."""
    import numpy as np
    import onnxruntime as ort

    out = tmp_path / "default"
    play.main(["--eval", "linear", "--max-duration", "7.5", "--out", str(out), "--no-progress"])
    recs = json.load(open(out / "metrics.json"))
    assert len(recs) == 6 and all(r["falls"] == 0 and r["dr"] < 0.05 for r in recs)  # 0.5 s of each line
    ckpt = torch.load(play.DEFAULT_CHECKPOINT, weights_only=False, map_location="cpu")
    assert not any("optimizer" in k for k in ckpt) and ckpt["meta"]["task"] == "anymal_d_arm_stand_cpu"
    cfg = load_task("anymal_d_arm_stand_cpu", ["env.sim.num_envs=1"])
    runner = Runner(envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env)), to_rsl_rl(cfg.train), log_dir=None,
                    meta={"task": "anymal_d_arm_stand_cpu", "mode": "rl"})
    runner.load(play.DEFAULT_CHECKPOINT, load_cfg={"actor": True, "critic": True, "iteration": True})
    module = runner.alg.get_policy().as_onnx().eval()
    x = torch.randn(64, module.input_size, generator=torch.Generator().manual_seed(0))
    session = ort.InferenceSession(os.path.join(os.path.dirname(play.DEFAULT_CHECKPOINT), "exports", "policy.onnx"))
    with torch.inference_mode():
        expected = module(x).numpy()
    np.testing.assert_allclose(session.run(None, {"obs": x.numpy()})[0], expected, atol=1e-5)
