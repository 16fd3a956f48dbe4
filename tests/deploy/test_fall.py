"""The one fall definition (deploy.fall): constructed states, the deploy controller's reading of a MuJoCo
state, and the evaluation env, whose terminations are that definition whatever the training curriculum."""

import math
import os

import mujoco
import numpy as np
import pytest
import torch

import robots
from envs.tasks import load_task
from deploy import fall, se3
from deploy.controller import Controller
from evaluation import DEFAULT_CHECKPOINT, make_env


@pytest.mark.parametrize("height,roll,pitch,force,expected", [
    (0.54, 0.0, 0.0, 0.0, False),   # standing
    (0.26, 0.99, -0.99, 0.9, False),  # just inside every limit
    (0.24, 0.0, 0.0, 0.0, True),    # too low
    (0.50, 1.01, 0.0, 0.0, True),   # rolled
    (0.50, 0.0, -1.01, 0.0, True),  # pitched (either sign)
    (0.50, 0.0, 0.0, 1.5, True),    # torso touches the ground
])
def test_fall_on_constructed_states(height, roll, pitch, force, expected):
    assert bool(fall.is_fall(height, roll, pitch, force)) is expected
    arrays = fall.is_fall(np.array([height, 0.54]), np.array([roll, 0.0]), np.array([pitch, 0.0]),
                          np.array([force, 0.0]))
    assert arrays.tolist() == [expected, False]
    tensors = fall.is_fall(torch.tensor([height]), torch.tensor([roll]), torch.tensor([pitch]), torch.tensor([force]))
    assert tensors.tolist() == [expected]


def test_roll_pitch_closed_form():
    # q = Rz(yaw) Ry(pitch) Rx(roll) with roll 0.3, pitch -0.2, yaw 1.0, composed from half-angle quaternions
    qz = np.array([math.cos(0.5), 0.0, 0.0, math.sin(0.5)])
    qy = np.array([math.cos(-0.1), 0.0, math.sin(-0.1), 0.0])
    qx = np.array([math.cos(0.15), math.sin(0.15), 0.0, 0.0])
    q = se3.quat_mul(qz, se3.quat_mul(qy, qx))
    np.testing.assert_allclose(se3.roll_pitch(q), [0.3, -0.2], atol=1e-12)


def test_controller_reads_the_fall_off_a_mujoco_state():
    onnx = os.path.join(os.path.dirname(DEFAULT_CHECKPOINT), "exports", "policy.onnx")  # the shipped policy
    model = mujoco.MjModel.from_xml_path(robots.ANYMAL_D_ARM.xml_path)
    ctrl, data = Controller(onnx, model), mujoco.MjData(model)
    default = robots.ANYMAL_D_ARM.default_pose(None)

    def state(height, roll):
        mujoco.mj_resetData(model, data)
        data.qpos[:3] = [0.0, 0.0, height]
        data.qpos[3:7] = [math.cos(roll / 2), math.sin(roll / 2), 0.0, 0.0]
        data.qpos[7:] = default
        mujoco.mj_forward(model, data)
        return ctrl.fell(data)

    assert not state(0.6, 0.0)
    assert state(0.6, 1.2)  # rolled over 1 rad
    assert state(0.2, 0.0)  # torso below 0.25 m (and on the ground)


def test_evaluation_env_terminations_are_the_fall_definition():
    """The CPU recipe ramps its torso-height termination to 0.40 m by iteration 500; the evaluation env
    uses the fixed 0.25 m (and the definition's tilt and contact limits) instead."""
    cfg = load_task("anymal_d_arm_stand_cpu", [])
    train_env = make_env(cfg, 1, "cpu", 651)
    t = train_env.cfg.terminations
    assert (t.min_base_height, t.max_roll_pitch, t.contact_force, t.torso_contact) == (
        fall.MIN_HEIGHT, fall.MAX_TILT, fall.CONTACT_FORCE, True)
    assert train_env.curriculum.min_base_height == fall.MIN_HEIGHT
    from envs import LocoManipEnv

    training = LocoManipEnv(load_task("anymal_d_arm_stand_cpu", ["env.sim.num_envs=1"]).env)
    training.set_iteration(651)
    assert training.curriculum.min_base_height > 0.3  # what the evaluation no longer uses
