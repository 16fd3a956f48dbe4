"""The deployment loop's random starts: the training reset distribution, reproducible per (seed, start); the
loop needs no torch."""

import math
import os
import subprocess
import sys

import mujoco
import numpy as np
import pytest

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


def test_the_deploy_loops_ground_is_the_envs_surface():
    """deploy.ground builds the surface the env uses (envs.mdp.terrain wraps it): the same heights at any point,
    and MuJoCo's heightfield holds it (a ray cast down from 2 m lands on height_at)."""
    import torch

    from deploy.ground import rough
    from deploy.sim_loop import evaluation_ground
    from envs.env_cfg import TerrainCfg
    from envs.mdp.terrain import rough_terrain

    cfg = TerrainCfg(num_levels=5, num_tiles=3, fixed_level=4)
    env_terrain = rough_terrain(cfg, seed=7)
    ground = rough(7, 5, 3, cfg.tile_size, cfg.resolution, cfg.max_bump_height, cfg.max_slope, fixed_level=4)
    xy = np.random.default_rng(0).uniform([0.0, 0.0], [40.0, 24.0], (200, 2))
    torch.testing.assert_close(torch.tensor(ground.height_at(xy), dtype=torch.float32),
                               env_terrain.height_at(torch.tensor(xy, dtype=torch.float32)), atol=1e-5, rtol=0)
    card_env = {"terrain": {"num_levels": 5, "num_tiles": 3, "tile_size": 8.0, "resolution": 0.1,
                            "max_bump_height": 0.05, "max_slope": 0.12, "type": "plane"}, "sim": {"seed": 7}}
    on_card = evaluation_ground(card_env, 4)  # a plane-trained policy's card still names its terrain settings
    np.testing.assert_allclose(on_card.height_at(xy), ground.height_at(xy))
    assert evaluation_ground(card_env, None) is None
    model = build_model(ROBOT, Physics(), CFG, on_card)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    geomid = np.zeros(1, dtype=np.int32)
    for x, y in xy[:20]:
        dist = mujoco.mj_ray(model, data, np.array([x, y, 2.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geomid)
        assert abs((2.0 - dist) - float(on_card.height_at([x, y]))) < 2e-3  # MuJoCo's triangles vs bilinear


def test_a_rough_start_stands_on_the_ground_of_the_middle_row():
    from deploy.ground import SPAWN_CLEARANCE, SPAWN_XY_JITTER, rough

    ground = rough(0, 5, 3, 8.0, 0.1, 0.05, 0.12, fixed_level=4)
    model = build_model(ROBOT, Physics(), CFG, ground)
    plane = build_model(ROBOT, Physics(), CFG)
    for k in range(16):
        q, ctrl = initial_state(model, ROBOT, CFG, seed=0, start=k, ground=ground)
        flat_q, _ = initial_state(plane, ROBOT, CFG, seed=0, start=k)
        np.testing.assert_array_equal(q[3:], flat_q[3:])  # the plane's draws come first: joints and heading alike
        assert 16.0 - SPAWN_XY_JITTER <= q[0] <= 24.0 + SPAWN_XY_JITTER  # level 2 of 5 spans x in [16, 24] m
        assert q[2] == pytest.approx(ROBOT.spawn_base_height + float(ground.height_at(q[:2])) + SPAWN_CLEARANCE)
