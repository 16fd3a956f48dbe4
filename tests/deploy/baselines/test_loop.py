"""The baselines in the torch-free deployment loop (deploy.baselines.loop): the whole-body IK on the robot
card of an exported policy stands and tracks a line; the decoupled baseline refuses a policy that was not
trained legs-only, and with one it gives the legs policy's leg targets and the arm IK's arm targets."""

import numpy as np
import pytest
import torch

import envs
from deploy import trajectories as tr
from deploy.baselines.loop import BaselineController, waypoint_twist
from deploy.sim_loop import Physics, build_model, initial_state, run_path
from deploy.suites import build_runs
from envs.tasks import load_task
from multicritic_ppo import Runner, to_rsl_rl

SMALL = ["train.actor.hidden_dims=[32, 32]", "train.critic.hidden_dims=[32, 32]", "env.sim.num_envs=1"]


def _onnx(tmp_path, task):
    cfg = load_task(task, SMALL)
    runner = Runner(envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env)), to_rsl_rl(cfg.train), log_dir=None,
                    meta={"task": task})
    torch.manual_seed(0)
    return runner.export(str(tmp_path / task), ["onnx"])["onnx"]


def test_waypoint_twist_is_the_finite_difference_of_the_poses():
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    q1 = np.array([np.cos(0.01), 0.0, 0.0, np.sin(0.01)])  # 0.02 rad about z
    lin, ang = waypoint_twist(np.array([0.1, 0.0, 0.2]), q1, (np.array([0.1, 0.002, 0.2]), q0), 0.02)
    np.testing.assert_allclose(lin, [0.0, -0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(ang, [0.0, 0.0, 1.0], atol=1e-9)
    assert not np.any(np.concatenate(waypoint_twist(np.ones(3), q1, None, 0.02)))


def test_whole_body_ik_stands_and_tracks_a_line_in_the_deployment_loop(tmp_path):
    """The stand recipe's card (arm weight compensated, wrist bent): 2 s of the 0.1 m/s line along y of T,
    at the card's physics; measured 0.7 cm mean (play.py --onnx ... --controller wbik)."""
    onnx = _onnx(tmp_path, "anymal_d_arm_stand_cpu")
    line_y = [r for r in build_runs(["linear"], ["standing"]) if r.name == "linear_y_standing_0.1"][0]
    rec = run_path(onnx, line_y, Physics(), max_duration=tr.APPROACH_S + tr.SETTLE_S + 2.0, controller="wbik")
    assert rec["falls"] == 0 and rec["controller"] == "wbik"
    assert rec["dr"] < 0.02 and rec["dtheta"] < 3.0
    assert rec["height_min"] > 0.45


def test_decoupled_needs_a_legs_only_policy_and_combines_its_targets(tmp_path):
    stand = _onnx(tmp_path, "anymal_d_arm_stand")
    legs = _onnx(tmp_path, "anymal_d_arm_walk_cpu")
    cfg = {"fixed_base": False, "fixed_base_height": 1.0, "arm_gravity_compensation": 1.0,
           "default_arm_pos": [0.0, -0.7, 1.4, 0.0, -1.0, 0.0], "init_joint_noise": 0.1, "init_yaw_range": 0.0}
    import robots

    model = build_model(robots.ANYMAL_D_ARM, Physics(), cfg)
    with pytest.raises(ValueError, match="legs-only policy"):
        BaselineController(stand, model, 0.02, "decoupled")
    with pytest.raises(ValueError, match="unknown baseline 'mpc'"):
        BaselineController(legs, model, 0.02, "mpc")
    import mujoco

    data = mujoco.MjData(model)
    data.qpos[:], data.ctrl[:] = initial_state(model, robots.ANYMAL_D_ARM, cfg, 0, 0)
    mujoco.mj_forward(model, data)
    ctrl = BaselineController(legs, model, 0.02, "decoupled")
    ctrl.reset_state(data)
    pos, quat = ctrl.ee_pose_t(data)
    ctrl.set_commands((0.2, 0.0, 0.0), pos + [0.0, 0.0, 0.01], quat, pos, quat)
    reference = BaselineController(legs, model, 0.02, "decoupled")  # the legs policy's own tick, same state
    reference.reset_state(data)
    reference.set_commands((0.2, 0.0, 0.0), pos + [0.0, 0.0, 0.01], quat, pos, quat)
    legs_targets = super(BaselineController, reference).act(data)
    targets = ctrl.act(data)
    arm = robots.ANYMAL_D_ARM.joint_indices("arm")
    leg = robots.ANYMAL_D_ARM.joint_indices("legs")
    np.testing.assert_allclose(targets[leg], legs_targets[leg])
    assert np.all(np.isfinite(targets)) and targets.shape == (18,)
    assert not np.allclose(targets[arm], data.qpos[ctrl.qadr][arm])  # the IK moves the arm up 1 cm
    assert not np.allclose(targets[arm], legs_targets[arm])  # the IK's arm targets, not the legs policy's held ones
    # ... and upward: the EE at the arm targets (base and legs as they are) lies above the EE now, more than sideways
    pos_b, quat_b, _, _ = ctrl.base(data)

    def ee_at(joints):
        ctrl.kin.update(ctrl.kin.configuration(pos_b, quat_b, joints))
        return ctrl.kin.pose(ctrl.kin.ee)[0]

    moved = data.qpos[ctrl.qadr].copy()
    moved[arm] = targets[arm]
    step = ee_at(moved) - ee_at(data.qpos[ctrl.qadr])
    assert step[2] > 0 and step[2] > 2 * np.abs(step[:2]).max(), step
    assert np.all(ctrl.last_action[arm] == 0.0)  # the legs policy's arm actions are observed as 0
