"""The torch-free deployment controller reproduces the training env's observations and the torch policy's
actions on the same states; its numpy maths agrees with envs.lie."""

import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation

import envs
from envs.tasks import load_task
from deploy import se3
from deploy.controller import Controller
from envs import lie
from multicritic_ppo import Runner, to_rsl_rl, to_rsl_rl_distillation

SMALL = ["train.actor.hidden_dims=[64, 32]", "train.critic.hidden_dims=[64, 32]"]


def test_numpy_lie_matches_torch():
    q1 = Rotation.random(20, random_state=0).as_quat(scalar_first=True)
    q2 = Rotation.random(20, random_state=1).as_quat(scalar_first=True)
    t = lambda x: torch.tensor(x, dtype=torch.float64)  # noqa: E731
    np.testing.assert_allclose(se3.boxminus(q1, q2), lie.boxminus(t(q1), t(q2)).numpy(), atol=1e-12)
    np.testing.assert_allclose(se3.yaw_quat(q1), lie.yaw_quat(t(q1)).numpy(), atol=1e-12)
    for goal in ([0.5, 0.2, 0.3], [0.0, 0.0, 1.0]):
        a = se3.reference_orientation(np.array(goal))
        from envs.mdp.commands.ee_trajectory import reference_orientation
        b = reference_orientation(t([goal]))[0].numpy()
        assert min(np.abs(a - b).max(), np.abs(a + b).max()) < 1e-9


def test_quat_to_matrix_is_scipys_rotation_matrix():
    q = Rotation.random(20, random_state=2).as_quat(scalar_first=True)
    np.testing.assert_allclose(se3.quat_to_matrix(3.0 * q), Rotation.from_quat(q, scalar_first=True).as_matrix(),
                               atol=1e-12)  # unnormalised input: normalised first
    np.testing.assert_allclose(se3.quat_to_matrix(q[0]), Rotation.from_quat(q[0], scalar_first=True).as_matrix(),
                               atol=1e-12)


def env_data(env, i):
    """Env i's MjData with the sensor readings of the env's own step (``get_data`` re-solves the contacts in
    ``mj_forward``, without the step's solver history, which moves the foot forces by several N)."""
    data = env.backend.get_data(i)
    data.sensordata[:] = env.backend.state.sensordata[i].double().numpy()
    return data


# the CPU recipe has arm gravity compensation and its own default arm pose (wrist bent, which moves the
# joint-position observations); the third case bends the wrist the other way; the last is the second robot
# (17 joints, a 5-DoF arm: robots/quadruped_arm5.py), which no code in deploy/ knows; the walk recipe holds
# its arm (env.actions.hold_arm), observes the legs only (joint terms and last actions select joints) and offsets
# its legs from the default pose (env.actions.leg_reference), also from the current joints; the whole-task CPU
# recipe offsets every joint from the default pose (the arm by up to 1 rad; static walk), and its
# distilled student reads the policy observations only: the controller computes no privileged term for it; the
# pose-command variant observes the next waypoint's pose instead of the twist; one case clamps each joint at its
# own c (the hips' HFE at 0.3, so the random policy's actions reach it, the arm at 2)
@pytest.mark.parametrize("task,frame,extra,student", [
    ("anymal_d_arm_stand", "base", [], False), ("anymal_d_arm", "control", [], False),
    ("anymal_d_arm_walk_cpu", "base", [], False),
    ("anymal_d_arm_walk_cpu", "base", ["env.actions.leg_reference=current"], False),
    ("anymal_d_arm_stand_cpu", "base", ["env.robot.default_arm_pos=[0.0, -0.7, 1.4, 0.0, 0.8, 0.0]"], False),
    ("anymal_d_arm_cpu", "base", [], False), ("anymal_d_arm_stand_cpu_pose", "base", [], False),
    ("anymal_d_arm_cpu", "base", ["env.actions.clamp={'.*_HFE': 0.3, arm: 2.0}"], False),
    ("anymal_d_arm_cpu", "control", ["env.observations.clean_copy=true"], True),
    ("quadruped_arm5_stand", "control", [], False)])
def test_controller_reproduces_env_observations_and_torch_actions(tmp_path, monkeypatch, task, frame, extra, student):
    """From a reset, the controller runs beside the env for 40 ticks on the env's own MuJoCo state with its own
    update rules (joint history, last action, gait phase, contacts, air times); only the commands (inputs)
    and the initial gait phase are taken from the env. Its observations equal the env's and its ONNX actions
    the torch policy's at every tick."""
    no_falls = ["env.terminations.torso_contact=false", "env.terminations.min_base_height=-1.0",
                "env.terminations.max_roll_pitch=4.0", "env.curriculum.min_base_height_start=null"]
    overrides = ["env.sim.num_envs=3", "env.randomization.enabled=false", "env.terrain.type=plane",
                 f"env.curriculum.command_frame={frame}", *SMALL, *extra, *no_falls]  # one episode of 40 ticks
    cfg = load_task(task, overrides)
    vec = envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env))
    runner = Runner(vec, (to_rsl_rl_distillation if student else to_rsl_rl)(cfg.train), log_dir=None,
                    meta={"task": task})
    torch.manual_seed(0)
    spread = 0.12 if cfg.env.actions.leg_reference == "default" else 0.05  # about the default pose a policy
    actor = runner.alg.get_policy()  # a non-trivial policy (the student's)     # needs more to move a foot
    for p in actor.parameters():
        p.data.normal_(0, spread)
    actor.obs_normalizer._std.fill_(2.0)
    paths = runner.export(str(tmp_path), ["onnx"])
    policy = runner.get_inference_policy()
    if student:  # no privileged term is called: the robot cannot measure them
        import deploy.observations as O

        for name in ("feet_contact", "feet_friction", "feet_air_time", "base_wrench", "base_push", "base_mass",
                     "ee_wrench", "ee_mass"):
            monkeypatch.setitem(O.TERMS, name, lambda *a, name=name, **k: pytest.fail(f"{name} was called"))
        assert list(policy.obs_groups) == ["policy"]
    env, i = vec.env, 1
    obs = env.reset()
    ctrl = Controller(paths["onnx"], env.backend.get_model(i), dt=env.step_dt)
    ctrl.reset_state(env_data(env, i))
    ctrl.phase = float(env.commands.gait.phase[i])  # the env draws its initial phase
    lifted = np.zeros(len(ctrl.in_contact), dtype=bool)
    clamped = np.zeros(len(ctrl.clamp), dtype=bool)  # a joint whose own clamp (c != 1) cut an action
    for tick in range(40):
        data = env_data(env, i)
        ee = env.commands.ee
        ctrl.set_commands(env.commands.base_velocity.command[i].numpy(), ee.waypoint_pos[i].numpy(),
                          ee.waypoint_quat[i].numpy(), ee.goal_pos[i].numpy(), ee.goal_quat[i].numpy())
        built = ctrl.observation(data)
        expected = torch.cat([obs[g] for g in policy.obs_groups], dim=-1)[i].numpy()
        np.testing.assert_allclose(built, expected, atol=2e-4, rtol=1e-4, err_msg=f"tick {tick}")
        with torch.inference_mode():
            actions = policy(obs)
        targets = ctrl.act(data)  # the controller's own history / last-action / phase update
        clamped |= (np.abs(actions[i].numpy() / ctrl.sigma) > ctrl.clamp) & (ctrl.clamp != 1.0)
        np.testing.assert_allclose(ctrl.last_action, env.action.observed(actions)[i].numpy(), atol=1e-5)
        np.testing.assert_allclose(targets, env.action.targets(actions, env.robot.joint_pos)[i].numpy(), atol=1e-5)
        obs, *_ = vec.step(actions)
        ctrl.update_contacts(env_data(env, i))
        lifted |= ~ctrl.in_contact.astype(bool)
        assert env.episode_length[i] == tick + 1  # no reset: one episode throughout
    assert lifted.any()  # a foot left the ground: the contact and air-time rules were exercised
    assert clamped.any() == bool(cfg.env.actions.clamp)  # a per-joint clamp was exercised where one is set


def test_deployment_model_is_the_trained_robot():
    """The deployment simulation builds the robot of the card: fixed base at its height, arm gravcomp."""
    import mujoco

    from deploy.sim_loop import Physics, build_model
    from robots import ANYMAL_D_ARM as R
    model = build_model(R, Physics(timestep=0.005, solver="cg"), {"fixed_base": True, "fixed_base_height": 0.8,
                                                                  "arm_gravity_compensation": 0.5})
    body = lambda name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    assert model.nq == R.num_joints and model.opt.timestep == 0.005  # no free joint: 18 joints only
    assert model.body_pos[body(R.base_body)][2] == pytest.approx(0.8)
    assert model.body_gravcomp[body("wrist")] == 0.5 and model.body_gravcomp[body(R.arm_base_body)] == 0.5
    assert model.body_gravcomp[body(R.base_body)] == 0.0
