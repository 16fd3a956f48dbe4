"""Adding a suite is one entry of the one suite table (deploy.suites.SUITES): a suite defined in this module
runs in the env rollout, in the deploy loop and in the tables, with nothing else changed."""

import os

import numpy as np
import pytest
import torch

from deploy import trajectories as tr
from deploy.commander import Commander
from deploy.sim_loop import Physics, path_runs, run_suites
from deploy.suites import APPROACH_S, SETTLE_S, SUITES, Suite, build_runs
from envs.eval import TorchOps, markdown_tables, records, rollout
from envs.tasks import load_task
from evaluation import DEFAULT_CHECKPOINT, make_env
from evaluation.modes import eval_runs
from evaluation.options import Options

START = np.array([0.55, -0.1, 0.2])  # [m] in T
DIAGONAL = Suite("Diagonal line", (tr.Path("diagonal", START + np.linspace(0.0, 1.0, 400)[:, None] * [0.0, 0.12, 0.16]),),
                 (0.1,))  # 0.2 m (0.12 along y, 0.16 along z) at 0.1 m/s: 2 s
STAND_ONNX = os.path.join(os.path.dirname(os.path.dirname(DEFAULT_CHECKPOINT)), "anymal_d_arm_stand_cpu", "exports",
                          "policy.onnx")


@pytest.fixture
def diagonal(monkeypatch):
    monkeypatch.setitem(SUITES, "diagonal", DIAGONAL)


def test_a_new_suite_is_one_entry_of_the_table(diagonal):
    runs = build_runs(["diagonal"], ["standing", "walking"])
    assert [(r.suite, r.name, r.base_command(0.5)) for r in runs] == [
        ("diagonal", "diagonal_standing_0.1", (0.0, 0.0, 0.0)), ("diagonal", "diagonal_walking_0.1", (0.2, 0.0, 0.0))]
    assert runs[0].duration == pytest.approx(2.0)
    with pytest.raises(ValueError, match="did you mean diagonal"):
        build_runs(["diagonl"])
    assert [r.name for r in eval_runs(Options(suites="diagonal"))] == ["diagonal_standing_0.1"]  # play.py --eval
    assert "diagonal" in {r.suite for r in eval_runs(Options(suites="all"))}
    assert [r.name for r in path_runs(["diagonal"])] == ["diagonal_standing_0.1"]  # the deploy loop's


def test_both_loops_command_the_new_suite_alike(diagonal):
    """1 s into the scored phase the EE is commanded half way along the line, with the reference orientation,
    by the env's commander (torch, float32) and the deploy loop's (numpy)."""
    run = build_runs(["diagonal"], ["standing"])[0]
    t = APPROACH_S + SETTLE_S + 1.0
    env = Commander([run], TorchOps("cpu"))
    env.begin(torch.zeros(1, 3), torch.tensor([[1.0, 0, 0, 0]]))
    deployed = Commander([run])
    deployed.begin(np.zeros((1, 3)), np.array([[1.0, 0, 0, 0]]))
    (pos, quat), (pos_np, quat_np) = env.desired(torch.tensor([t])), deployed.desired(np.array([t]))
    np.testing.assert_allclose(pos_np[0], START + [0.0, 0.06, 0.08], atol=1e-9)
    np.testing.assert_allclose(pos[0].numpy(), pos_np[0], atol=1e-6)
    np.testing.assert_allclose(quat[0].numpy(), quat_np[0], atol=1e-6)


def test_the_new_suite_runs_in_the_env_the_deploy_loop_and_the_tables(diagonal):
    runs = build_runs(["diagonal"], ["standing"])
    env = make_env(load_task("anymal_d_arm_stand", []), len(runs), "cpu", 0)
    hold = lambda obs: (env.scene.default_joint_pos - env.robot.joint_pos) / env.action.scale  # noqa: E731
    (rec,) = records(rollout(env, hold, runs, max_duration=7.2, progress=False))  # 0.2 s scored
    assert (rec["suite"], rec["name"], rec["duration_s"]) == ("diagonal", "diagonal_standing_0.1", 0.2)
    assert "| Diagonal line | standing | 0.1 |" in markdown_tables([rec])
    (deployed,) = run_suites(STAND_ONNX, ["diagonal"], Physics(), max_duration=7.1)
    assert (deployed["suite"], deployed["name"], deployed["falls"]) == ("diagonal", "diagonal_0.1", 0)
    # the ticks at 7.00, 7.02, ..., 7.10 s are scored (the env's float32 clock reaches 7.0 a hair late: 10 steps)
    assert deployed["duration_s"] == pytest.approx(0.12) and 0.0 < deployed["dr"] < 0.1
