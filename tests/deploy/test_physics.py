"""The deploy loop's physics settings: the training physics read from a card, the model they build, and the
sim-to-sim change against it (the sim-to-sim check's 20 %)."""

import mujoco
import pytest

import robots
from deploy.sim_loop import Physics, build_model, change_line, mean_change

CFG = {"fixed_base": False, "fixed_base_height": 1.0, "arm_gravity_compensation": 0.0}


def test_training_physics_comes_from_the_card_over_the_mjcf():
    robot = robots.ANYMAL_D_ARM
    assert Physics.trained({"decimation": 8}, robot) == Physics(0.0025, "newton") == Physics()  # the MJCF's
    cpu = Physics.trained({"decimation": 4, "timestep": 0.005, "solver": "pgs", "iterations": 10}, robot)
    assert cpu == Physics(0.005, "pgs", 10) and cpu.label == "200 Hz pgs it 10"
    model = build_model(robot, cpu, CFG)
    assert (model.opt.timestep, model.opt.solver, model.opt.iterations) == (0.005, mujoco.mjtSolver.mjSOL_PGS, 10)
    model = build_model(robot, Physics(0.001, "newton", tolerance=1e-6), CFG)
    assert (model.opt.iterations, model.opt.tolerance) == (100, 1e-6)  # iterations: the MJCF's


def test_change_against_the_training_physics():
    ref = [{"dr": 0.02, "dtheta": 5.0, "falls": 0}, {"dr": 0.04, "dtheta": 7.0, "falls": 0}]  # means 0.03, 6
    other = [{"dr": 0.03, "dtheta": 6.0, "falls": 0}, {"dr": 0.039, "dtheta": 6.6, "falls": 0}]  # 0.0345, 6.3
    assert mean_change(ref, other, "dr") == pytest.approx(0.15)
    assert mean_change(ref, other, "dtheta") == pytest.approx(0.05)
    assert change_line(ref, other).endswith("(within 20 %)")
    worse = [dict(r, dr=r["dr"] * 1.25) for r in ref]
    assert "+25.0%" in change_line(ref, worse) and change_line(ref, worse).endswith("(NOT within 20 %)")
    fell = [dict(r, falls=1) for r in ref]  # same tracking, but falls
    assert change_line(ref, fell).endswith("(NOT within 20 %)")
