"""The plant every shipped policy's task trains on is the paper's robot: at rest the feet carry its whole weight.

Body gravity compensation (``env.robot.arm_gravity_compensation`` > 0) lifts the arm's bodies with forces no
drive could make, so the feet carry less than the robot's weight (505 N of 605 N with fraction 1). The tasks are
the ones of the shipped checkpoints (``checkpoints/*/model.pt``), read at their last stage."""

import glob
import os

import pytest
import torch

from envs import LocoManipEnv
from envs.tasks import load_task
from evaluation import checkpoint_info

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHIPPED_TASKS = sorted({checkpoint_info(f)[0] for f in glob.glob(os.path.join(ROOT, "checkpoints", "*", "model.pt"))})
AT_REST = ["env.sim.num_envs=1", "env.randomization.enabled=false", "env.terrain.type=plane",
           "env.robot.init_joint_noise=0.0", "env.sim.episode_length_s=100.0"]


def foot_load_at_rest(env: LocoManipEnv, steps: int = 250, average: int = 100) -> float:
    """Vertical foot force [N] summed over the feet, averaged over the last ``average`` of ``steps`` control
    steps with the joint targets at the default pose (a = (q0 - q) / scale)."""
    loads = []
    for k in range(steps):
        env.step((env.scene.default_joint_pos - env.robot.joint_pos) / env.action.scale)
        if k >= steps - average:
            loads.append(float(env.robot.foot_force_w[0, :, 2].sum()))
    return sum(loads) / len(loads)


def test_the_shipped_tasks_are_found():
    assert {"anymal_d_arm_stand_cpu", "anymal_d_arm_walk_cpu"} <= set(SHIPPED_TASKS) and len(SHIPPED_TASKS) >= 3


@pytest.mark.parametrize("task", SHIPPED_TASKS)
def test_at_rest_the_feet_carry_the_robots_whole_weight(task):
    """sum_f F_z,f = (sum of MuJoCo's body masses) |g| within 1 %, at the task's last stage."""
    cfg = load_task(task, AT_REST, iteration=10**9)
    env = LocoManipEnv(cfg.env)
    model = env.scene.model
    weight = float(model.body_mass.sum()) * float(torch.tensor(model.opt.gravity).norm())
    assert weight == pytest.approx(605.0, rel=0.02)  # ANYmal-D with the arm: ~61.7 kg
    assert foot_load_at_rest(env) == pytest.approx(weight, rel=0.01)


def test_body_gravity_compensation_takes_the_arms_weight_off_the_feet():
    """The explicit option (fraction 1): the feet carry the weight less the arm's (~100 N of 605 N)."""
    env = LocoManipEnv(load_task("anymal_d_arm_stand_cpu", [*AT_REST, "env.robot.arm_gravity_compensation=1.0"]).env)
    model = env.scene.model
    weight = float(model.body_mass.sum()) * float(torch.tensor(model.opt.gravity).norm())
    assert foot_load_at_rest(env) == pytest.approx(weight - 100.0, abs=10.0)
