"""The deployment loop's random starts: the training reset distribution, reproducible per (seed, start); the
loop needs no torch."""

import math
import os
import subprocess
import sys

import mujoco
import numpy as np

import robots
from deploy import se3
from deploy.sim_loop import Physics, build_model, initial_state

ROBOT = robots.ANYMAL_D_ARM
CFG = {"fixed_base": False, "fixed_base_height": 1.0, "arm_gravity_compensation": 0.0, "default_arm_pos": None,
       "init_joint_noise": 0.1, "init_yaw_range": math.pi}


def test_starts_are_reproducible_distinct_and_inside_the_reset_distribution():
    model = build_model(ROBOT, Physics(), CFG)
    default = ROBOT.default_pose(None)
    states = [initial_state(model, ROBOT, CFG, seed=0, start=k) for k in range(64)]
    np.testing.assert_array_equal(initial_state(model, ROBOT, CFG, 0, 5)[0], states[5][0])  # same (seed, start)
    assert not np.array_equal(initial_state(model, ROBOT, CFG, 1, 5)[0], states[5][0])  # another seed
    qpos = np.array([q for q, _ in states])
    offsets = qpos[:, 7:] - default
    assert np.abs(offsets).max() <= 0.1 + 1e-12 and np.abs(offsets).max() > 0.09 and offsets.std() > 0.04
    for q, ctrl in states:  # the drives start at the start's joints; the base upright at the spawn height
        np.testing.assert_array_equal(ctrl, q[7:])
        assert q[2] == ROBOT.spawn_base_height and np.allclose(se3.roll_pitch(q[3:7]), 0.0, atol=1e-12)
    yaws = np.array([2 * math.atan2(q[6], q[3]) for q, _ in states])
    assert np.abs(yaws).max() <= math.pi and yaws.min() < -2.0 and yaws.max() > 2.0
    data = mujoco.MjData(model)
    data.qpos[:] = states[0][0]
    mujoco.mj_forward(model, data)  # a valid state
    assert np.isfinite(data.qacc).all()


def test_the_deploy_loop_imports_without_torch():
    """The torch-free deployment: the loop, the suite table, the commander and the metrics import with torch
    unavailable (an import of it fails)."""
    code = ("import sys; sys.modules['torch'] = None\n"
            "import deploy.sim_loop, deploy.suites, deploy.commander, deploy.metrics, deploy.baselines.loop\n"
            "print('imported')")
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "imported", done.stderr
