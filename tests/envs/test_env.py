"""The environment end to end: observation layout, noise, randomization, time-outs, divergence, tasks."""

import gymnasium
import numpy as np
import pytest
import torch

import envs
from cfg import TASKS
from envs.tasks import load_task
from envs import lie
from envs.mdp import errors
from envs.env import LocoManipEnv

POLICY = ["joint_pos_history", "projected_gravity", "base_lin_vel", "base_ang_vel", "joint_pos", "joint_vel", "actions",
          "base_velocity_command", "ee_twist_command", "ee_goal_pose_command", "swing_height_command"]
POLICY_DIMS = [72, 3, 3, 3, 18, 18, 18, 3, 6, 7, 4]  # ANYmal-D + 6-DoF arm: 18 joints, 4 feet, 4 history steps
PRIVILEGED = ["feet_contact", "feet_friction", "feet_air_time", "base_wrench", "base_push", "base_mass", "ee_wrench",
              "ee_mass"]
PRIVILEGED_DIMS = [4, 4, 4, 6, 6, 1, 6, 1]


def slices(dims):
    ends = np.cumsum(dims)
    return [slice(int(e - d), int(e)) for d, e in zip(dims, ends)]


POL, PRIV = dict(zip(POLICY, slices(POLICY_DIMS))), dict(zip(PRIVILEGED, slices(PRIVILEGED_DIMS)))


def make_env(task="anymal_d_arm_stand", n=4, overrides=()):
    env = LocoManipEnv(load_task(task, [f"env.sim.num_envs={n}", *overrides]).env)
    env.reset()
    return env


def test_observation_dimensions_and_order():
    env = make_env()
    obs = env.obs
    assert obs["policy"].shape == (4, 155) and obs["privileged"].shape == (4, 32)
    assert env.observations.slices == {"policy": POL, "privileged": PRIV}  # inferred from the terms' outputs
    p, robot = obs["policy"], env.robot
    torch.testing.assert_close(p[:, POL["joint_pos"]], robot.joint_pos - env.scene.default_joint_pos)
    torch.testing.assert_close(p[:, POL["projected_gravity"]], torch.tensor([0.0, 0, -1]).expand(4, 3), atol=1e-5,
                               rtol=0)
    torch.testing.assert_close(p[:, POL["base_velocity_command"]], env.commands.base_velocity.command)
    torch.testing.assert_close(p[:, POL["swing_height_command"]], env.commands.gait.swing_height)
    ee = env.commands.ee_command_in_frame(robot, env.curriculum.use_control_frame)
    torch.testing.assert_close(p[:, POL["ee_twist_command"]], torch.cat((ee.lin, ee.ang), -1))
    torch.testing.assert_close(p[:, POL["ee_goal_pose_command"]], torch.cat((ee.goal_pos, ee.goal_quat), -1))
    # right after the reset the history holds the reset pose
    torch.testing.assert_close(p[:, POL["joint_pos_history"]], (robot.joint_pos - env.scene.default_joint_pos).repeat(1, 4))
    actions = 0.1 * torch.randn(4, 18)
    env.step(actions)
    torch.testing.assert_close(env.obs["policy"][:, POL["actions"]], actions)
    hist = env.obs["policy"][:, POL["joint_pos_history"]].view(4, 4, 18)
    torch.testing.assert_close(hist[:, 0], p[:, POL["joint_pos"]])  # the previous step comes first
    # two steps more (other actions): the history rolls, most recent first -- q_2, q_1, then the reset pose twice
    seen = [p[:, POL["joint_pos"]], env.obs["policy"][:, POL["joint_pos"]]]
    env.step(-actions)
    seen.append(env.obs["policy"][:, POL["joint_pos"]])
    env.step(0.5 * actions)
    assert (env.episode_length == 3).all()  # no env was reset on the way
    assert not torch.allclose(seen[2], seen[1])  # the order is visible
    hist = env.obs["policy"][:, POL["joint_pos_history"]].view(4, 4, 18)
    for k, q in enumerate([seen[2], seen[1], seen[0], seen[0]]):
        torch.testing.assert_close(hist[:, k], q)



def test_legs_only_task_holds_the_arm_and_observes_the_legs():
    """anymal_d_arm_walk_cpu: the arm's targets are its default pose whatever its actions, its actions are kept
    as 0, and the policy's joint terms and last actions have the 12 leg joints only (48 + 3 + 3 + 3 + 12 + 12
    + 12 + 3 + 4 = 100 values: no arm joint, no EE command)."""
    env = make_env("anymal_d_arm_walk_cpu", n=2)
    slices = env.observations.slices["policy"]
    assert env.obs["policy"].shape == (2, 100) and slices["actions"] == slice(81, 93)
    legs, arm = env.scene.joint_ids("legs"), env.scene.joint_ids("arm")
    actions = 0.5 * torch.ones(2, 18)
    targets = env.action.targets(env.action.observed(actions), env.robot.joint_pos)
    torch.testing.assert_close(targets[:, arm], env.scene.default_joint_pos[arm].expand(2, -1))
    env.step(actions)
    assert (env.buffers.actions[:, arm] == 0).all() and (env.buffers.actions[:, legs] == 0.5).all()
    torch.testing.assert_close(env.obs["policy"][:, slices["actions"]], torch.full((2, 12), 0.5))
    torch.testing.assert_close(env.obs["policy"][:, slices["joint_pos"]],
                               env.robot.joint_pos[:, legs] - env.scene.default_joint_pos[legs])

def test_critic_only_terms_on_a_constructed_state():
    """ee_waypoint_error = (v_EE, w_EE) dt unsaturated; ee_trajectory_phase = (clamp(t/D), max(D - t, 0), hold);
    ee_pose flips the quaternion to w >= 0 (the same rotation)."""
    from types import SimpleNamespace as NS
    from envs.mdp import observations as O
    ee = NS(lin_vel=torch.tensor([[10.0, 0, 0], [0, -1.0, 0]]), ang_vel=torch.tensor([[0, 0, 5.0], [0, 0, 0]]),
            elapsed=torch.tensor([1.0, 5.0]), duration=torch.tensor([4.0, 4.0]), hold_left=torch.tensor([0.7, 0.2]))
    robot = NS(ee_pos_t=torch.tensor([[0.5, 0, 0.3], [0.1, 0.2, 0.3]]),
               ee_quat_t=torch.tensor([[-0.5, 0.5, 0.5, 0.5], [1.0, 0, 0, 0]]))
    env = NS(commands=NS(ee=ee), robot=robot, step_dt=0.02)
    torch.testing.assert_close(O.ee_waypoint_error(env), torch.tensor([[0.2, 0, 0, 0, 0, 0.1], [0, -0.02, 0, 0, 0, 0]]))
    torch.testing.assert_close(O.ee_trajectory_phase(env), torch.tensor([[0.25, 3.0, 0.7], [1.0, 0.0, 0.2]]))
    torch.testing.assert_close(O.ee_pose(env), torch.tensor([[0.5, 0, 0.3, 0.5, -0.5, -0.5, -0.5],
                                                             [0.1, 0.2, 0.3, 1.0, 0, 0, 0]]))


def test_walk_and_reach_recipe_critics_read_a_group_the_actor_does_not():
    """anymal_d_arm_cpu: the critics' extra group holds the waypoint error (6), the phase (3) and the EE pose (7);
    the actor's groups are the paper's (155 + 32), so the student and the deploy loop are unchanged."""
    cfg = load_task("anymal_d_arm_cpu", ["env.sim.num_envs=3"])
    assert cfg.train.obs_groups == {"actor": ("policy", "privileged"), "critic": ("policy", "privileged", "critic_task")}
    env = LocoManipEnv(cfg.env)
    env.reset()
    for _ in range(5):
        env.step(0.2 * torch.randn(3, 18))
    obs, ee, robot = env.obs, env.commands.ee, env.robot
    assert obs["policy"].shape == (3, 155) and obs["privileged"].shape == (3, 32) and obs["critic_task"].shape == (3, 16)
    c = obs["critic_task"]
    torch.testing.assert_close(c[:, :3], ee.waypoint_pos - robot.ee_pos_t)  # the next step's waypoint, unsaturated
    angle = lie.quat_angle(lie.boxplus(robot.ee_quat_t, c[:, 3:6]), ee.waypoint_quat)  # EE boxplus error = waypoint
    torch.testing.assert_close(angle, torch.zeros(3), atol=1e-3, rtol=0)
    torch.testing.assert_close(c[:, 9:12], robot.ee_pos_t)
    assert ((c[:, 6] >= 0) & (c[:, 6] <= 1) & (c[:, 7] >= 0)).all()


def test_noise_only_when_configured():
    env = make_env()
    a, b = env.observations.compute(env), env.observations.compute(env)
    torch.testing.assert_close(a["policy"], b["policy"])
    noisy = make_env(overrides=["env.observations.noise=true", "env.observations.clean_copy=true"])
    obs = noisy.observations.compute(noisy)
    diff = obs["policy"] - obs["policy_clean"]
    for name, bound in noisy.cfg.observations.noise_ranges.items():
        d = diff[:, POL[name]].abs()
        assert d.max() <= bound + 1e-6 and d.max() > 0.3 * bound
    for name in ("actions", "base_velocity_command", "ee_twist_command", "ee_goal_pose_command"):
        assert diff[:, POL[name]].abs().max() == 0
    torch.testing.assert_close(obs["privileged"], noisy.observations.compute(noisy)["privileged"])


def test_randomized_values_in_range_and_in_privileged_obs():
    no_falls = ["env.terminations.torso_contact=false", "env.terminations.min_base_height=-1.0",
                "env.terminations.max_roll_pitch=4.0"]  # episodes last while the disturbances switch
    env = make_env("anymal_d_arm", n=64, overrides=no_falls)
    r, priv = env.randomized, env.obs["privileged"]
    assert ((r.friction >= 0.5) & (r.friction <= 1.2)).all() and r.friction.std() > 0.1
    assert ((r.dynamic_friction >= 0.3) & (r.dynamic_friction <= 1.2)).all()
    assert ((r.torso_mass_delta >= -10) & (r.torso_mass_delta <= 10)).all()
    assert ((r.ee_mass >= 0) & (r.ee_mass <= 1.8)).all()
    torch.testing.assert_close(priv[:, PRIV["feet_friction"]], r.friction)
    torch.testing.assert_close(priv[:, PRIV["base_mass"]][:, 0], r.torso_mass_delta)
    torch.testing.assert_close(priv[:, PRIV["ee_mass"]][:, 0], r.ee_mass)
    base, ee = env.scene.base_body, env.scene.ee_payload_body
    for i in (0, 7):
        model = env.backend.get_model(i)
        assert model.body_mass[base] == pytest.approx(env.scene.model.body_mass[base] + float(r.torso_mass_delta[i]),
                                                      rel=1e-5)
        assert model.body_mass[ee] == pytest.approx(float(r.ee_mass[i]), abs=1e-5)
        feet = env.scene.foot_geoms.numpy()
        np.testing.assert_allclose(model.geom_friction[feet, 0], r.friction[i].numpy(), rtol=1e-5)
    for _ in range(100):  # disturbances switch on within their off-interval (<= 5 s = 250 steps); 2 s here
        env.step(torch.zeros(64, 18))
    on = r.torso_wrench.on
    assert on.any()
    w = r.torso_wrench.value[on]
    assert (w[:, :3].abs() <= 50).all() and (w[:, 3:].abs() <= 20).all() and w[:, :3].abs().max() > 10
    obs_w = env.obs["privileged"][:, PRIV["base_wrench"]][on]
    q = env.robot.base_quat_w[on]
    torch.testing.assert_close(obs_w[:, :3], lie.quat_apply_inv(q, w[:, :3]), atol=1e-4, rtol=1e-4)
    assert (r.ee_force.value.abs() <= 3).all()


def test_constant_probe_replaces_a_privileged_term_and_keeps_the_layout():
    # a teacher that "believes" in 1.8 kg whatever it carries: the ee_mass slot reads 1.8, the physics keeps
    # its own payload, every other slot and the group's size are the measured ones
    probe = ["env.observations.groups.privileged.ee_mass={func: constant, params: {value: [1.8]}}"]
    env = make_env("anymal_d_arm", n=3, overrides=probe)
    priv = env.obs["privileged"]
    assert priv.shape == (3, sum(PRIVILEGED_DIMS))
    torch.testing.assert_close(priv[:, PRIV["ee_mass"]], torch.full((3, 1), 1.8))
    torch.testing.assert_close(priv[:, PRIV["base_mass"]][:, 0], env.randomized.torso_mass_delta)
    assert (env.randomized.ee_mass <= 1.8).all() and (env.randomized.ee_mass != 1.8).all()


def test_time_outs_are_truncations():
    env = make_env("anymal_d_arm_fixed", n=3, overrides=["env.sim.episode_length_s=0.1"])
    assert env.max_episode_length == 5
    vec = envs.RslRlVecEnv(env)
    for step in range(5):
        _, _, dones, extras = vec.step(torch.zeros(3, 18))
        expect = step == 4
        assert dones.tolist() == [expect] * 3 and extras["time_outs"].tolist() == [expect] * 3
        assert not env.terminated.any()
    assert (env.episode_length == 0).all()  # reset after the time-out
    assert extras["reward_groups"].shape == (3, 1) and extras["reward_group_names"] == ["mani"]  # arm only
    assert envs.make("anymal_d_arm_stand", num_envs=2).reward_group_names == ["loco", "mani", "cs"]


def test_fall_on_the_last_step_is_a_termination_not_a_time_out():
    # one-step episodes whose only step always "falls" (torso below 10 m): both conditions hold at once
    env = make_env("anymal_d_arm_stand", n=2, overrides=["env.sim.episode_length_s=0.02",
                                                          "env.terminations.min_base_height=10.0"])
    assert env.max_episode_length == 1
    _, _, _, terminated, time_out, _ = env.step(torch.zeros(2, 18))
    assert terminated.tolist() == [True, True] and time_out.tolist() == [False, False]


def test_nan_env_is_reset_and_counted_others_continue():
    ref, env = make_env(), make_env()
    actions = 0.05 * torch.randn(4, 18, generator=torch.Generator().manual_seed(0))
    for _ in range(3):
        ref.step(actions)
        env.step(actions)
    env.backend._qvel[2, 8] = float("nan")  # inject a NaN into env 2's state
    ref.step(actions)
    obs, reward, _, terminated, time_out, info = env.step(actions)
    assert info["diverged"].tolist() == [False, False, True, False]
    assert env.num_diverged == 1 and info["log"]["sim/diverged_envs"] == 1
    assert env.episode_length.tolist() == [4, 4, 0, 4]
    assert torch.isfinite(obs["policy"]).all() and torch.isfinite(reward).all() and reward[2] == 0
    assert not terminated[2] and not time_out[2]
    keep = [0, 1, 3]
    np.testing.assert_array_equal(env.backend._qpos[keep], ref.backend._qpos[keep])
    torch.testing.assert_close(env.robot.ee_pos_w[keep], ref.robot.ee_pos_w[keep])
    env.step(actions)  # the run goes on
    assert torch.isfinite(env.obs["policy"]).all()


def test_broken_actions_reset_their_env_and_large_ones_move_by_the_clamp():
    """inf in env 1 and 1e30 (> ACTION_LIMIT sigma) in env 2: divergences (reset, counted, no reward); 5 sigma in
    env 3: the joints move by the clamp (as with sigma) and the observation shows the action as given;
    env 0 steps as the reference. The deploy controller uses the same limit."""
    from deploy.controller import ACTION_LIMIT
    from envs.mdp.actions import ACTION_LIMIT as ENV_LIMIT

    assert ACTION_LIMIT == ENV_LIMIT
    ref, env = make_env(), make_env()
    sigma = env.cfg.actions.sigma
    actions = 0.05 * torch.randn(4, 18, generator=torch.Generator().manual_seed(1))
    for _ in range(2):
        ref.step(actions)
        env.step(actions)
    bad, clamped = actions.clone(), actions.clone()
    bad[1, 3], bad[2, 0], bad[3] = float("inf"), 1e30, 5.0 * sigma
    clamped[3] = sigma
    ref.step(clamped)
    obs, reward, _, terminated, _, info = env.step(bad)
    assert info["diverged"].tolist() == [False, True, True, False] and env.num_diverged == 2
    assert env.episode_length.tolist() == [3, 0, 0, 3] and (reward[1:3] == 0).all() and torch.isfinite(reward).all()
    torch.testing.assert_close(env.backend.state.qpos[[0, 3]], ref.backend.state.qpos[[0, 3]], rtol=0, atol=0)
    assert (obs["policy"][3, POL["actions"]] == 5.0 * sigma).all() and (obs["policy"][1:3, POL["actions"]] == 0).all()
    assert torch.isfinite(obs["policy"]).all()


def test_frame_curriculum_switch_and_mixture():
    env = make_env("anymal_d_arm_fixed", n=200, overrides=["env.curriculum.switch_iteration=10"])
    assert not env.curriculum.use_control_frame.any()
    env.set_iteration(9)
    assert not env.curriculum.use_control_frame.any()
    env.set_iteration(10)
    assert env.curriculum.use_control_frame.all()
    mix = make_env("anymal_d_arm_fixed", n=400, overrides=["env.curriculum.command_frame=mixture"])
    assert abs(mix.curriculum.use_control_frame.float().mean().item() - 0.5) < 0.08
    ctrl = make_env("anymal_d_arm_fixed", n=4, overrides=["env.curriculum.command_frame=control"])
    assert ctrl.curriculum.use_control_frame.all()


@pytest.mark.parametrize("task", TASKS.names())
def test_every_task_steps_through_both_adapters(task):
    vec = envs.make(task, num_envs=4)
    obs = vec.get_observations()
    g = torch.Generator().manual_seed(1)
    for _ in range(100):  # 2 s of random actions: the floating robots fall and reset
        obs, reward, dones, extras = vec.step(torch.randn(4, vec.num_actions, generator=g))
        assert torch.isfinite(obs["policy"]).all() and torch.isfinite(obs["privileged"]).all()
        assert torch.isfinite(reward).all() and reward.shape == (4,)
        assert extras["reward_groups"].shape == (4, len(vec.reward_group_names))
    venv = gymnasium.make_vec(TASKS.get(task).gym_id, num_envs=3)
    obs, _ = venv.reset(seed=0)
    assert venv.observation_space.contains(obs)
    for _ in range(60):
        obs, reward, terminated, truncated, infos = venv.step(venv.action_space.sample())
        assert venv.observation_space.contains(obs)
        assert np.isfinite(reward).all() and reward.dtype == np.float32
        assert terminated.dtype == bool and truncated.shape == (3,)


def stage_points(task):
    """(iteration, student iteration) at which each stage of the task starts: its stages, then its distillation
    stages over the last stage's settings."""
    plain = load_task(task)
    points = [(st.start_iteration, None) for st in plain.stages]
    last = points[-1][0] if points else 0
    return points + [(last, st.start_iteration) for st in plain.distillation_stages]


@pytest.mark.parametrize("task, point", [(t, p) for t in TASKS.names() for p in stage_points(t)])
def test_every_stage_of_every_task_builds_its_env(task, point):
    """A stage's settings (and its terms' parameters) are checked when its env is built: a typo would otherwise
    stop a run hours in, at the stage's first iteration."""
    iteration, student = point
    env = LocoManipEnv(load_task(task, ["env.sim.num_envs=1"], iteration=iteration, student_iteration=student).env)
    env.reset()
    env.step(torch.zeros(1, env.num_actions))


def test_tracking_metrics_are_the_errors_the_rewards_see():
    # Constructed state: the EE stands still (commanded twist 0) but was 5 cm (3-4-5) and 0.3 rad about z away
    # one step ago, so the step errors are exactly 0.05 m and 0.3 rad; plus |v_xy - v_hat| = |(0.3, 0.4)| = 0.5.
    env = make_env(n=2)
    ee = env.commands.ee
    ee.lin_vel, ee.ang_vel = torch.zeros(2, 3), torch.zeros(2, 3)
    env.commands.base_velocity.command = torch.tensor([0.3, 0.4, 0.0]) + torch.cat(
        [env.robot.base_lin_vel_b[:, :2], torch.zeros(2, 1)], dim=-1)
    env.buffers.prev_ee_pos_t = env.robot.ee_pos_t - torch.tensor([0.03, 0.04, 0.0])
    env.buffers.prev_ee_quat_t = lie.boxplus(env.robot.ee_quat_t, torch.tensor([[0.0, 0.0, 0.3]] * 2))
    env._accumulate_metrics()
    env.episode_length[:] = 1
    log = env._episode_log(torch.arange(2))
    assert log["metrics/ee_pos_error"].item() == pytest.approx(0.05, abs=1e-5)
    assert log["metrics/ee_orient_error"].item() == pytest.approx(0.3, abs=1e-5)
    assert log["metrics/base_vel_error"].item() == pytest.approx(0.5, abs=1e-5)


def test_the_path_velocity_error_reads_the_waypoints_of_two_consecutive_commands():
    """After two steps the buffers hold the waypoints the two commands aimed at, and the error is the measured
    EE step minus the waypoint step, over dt (the protocol's dr_dot per step)."""
    env = make_env(n=2)
    zero = torch.zeros(2, env.num_actions)
    waypoints, ee = [], [env.robot.ee_pos_t.clone()]
    for _ in range(2):
        waypoints.append(env.commands.ee.waypoint_pos.clone())
        env.step(zero)
        ee.append(env.robot.ee_pos_t.clone())
    torch.testing.assert_close(env.buffers.waypoint_pos_t, waypoints[1])
    torch.testing.assert_close(env.buffers.prev_waypoint_pos_t, waypoints[0])
    expected = ((ee[2] - ee[1]) - (waypoints[1] - waypoints[0])) / env.step_dt
    torch.testing.assert_close(errors.ee_path_vel_error(env), expected)


def test_configured_default_arm_pose_is_the_reset_pose_and_the_observation_reference():
    arm = [0.0, -0.7, 1.4, 0.0, -1.0, 0.0]
    env = make_env(n=2, overrides=[f"env.robot.default_arm_pos={arm}", "env.robot.init_joint_noise=0.0"])
    torch.testing.assert_close(env.robot.joint_pos[:, 4], torch.full((2,), -1.0), atol=1e-5, rtol=0)
    torch.testing.assert_close(env.scene.default_joint_pos[:6], torch.tensor(arm))
    p = env.obs["policy"]
    torch.testing.assert_close(p[:, POL["joint_pos"]], env.robot.joint_pos - env.scene.default_joint_pos)
    with pytest.raises(ValueError, match="wrist_flexion = -2.5 rad is outside"):
        make_env(n=1, overrides=["env.robot.default_arm_pos=[0, -0.7, 1.4, 0, -2.5, 0]"])
    with pytest.raises(ValueError, match="needs 6 values"):
        make_env(n=1, overrides=["env.robot.default_arm_pos=[0, -0.7]"])


def test_env_applies_the_reward_schedule_of_the_curriculum_and_checks_it_at_construction():
    change = "env.curriculum.reward_changes=[{iteration: 5, term: mani/ee_orient_exp, weight: 2.0, params: {s: 0.05}}]"
    env = make_env(n=1, overrides=[change])
    k = env.rewards.term_names.index("mani/ee_orient_exp")
    assert env.rewards.terms[k].params == {"s": 0.01} and env.rewards.weights[k].item() == pytest.approx(4.0 * env.step_dt)
    env.set_iteration(5)
    assert env.rewards.terms[k].params == {"s": 0.05} and env.rewards.weights[k].item() == pytest.approx(2.0 * env.step_dt)
    with pytest.raises(ValueError, match="no reward term 'mani/ee_orient'"):
        make_env(n=1, overrides=["env.curriculum.reward_changes=[{iteration: 5, term: mani/ee_orient}]"])


def test_a_new_observation_term_is_one_function_plus_config(tmp_path, monkeypatch):
    """A term function in its own module, added to a group by an override: its size is inferred from its
    output, its parameters are checked, and it lands where the config puts it."""
    (tmp_path / "my_obs.py").write_text(
        "def ee_height_above(env, offset=0.0):\n    return env.robot.ee_pos_w[:, 2:3] - offset\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    env = make_env(n=2, overrides=["env.observations.groups.privileged.ee_z={func: 'my_obs:ee_height_above', "
                                   "params: {offset: 0.5}}"])
    cols = env.observations.slices["privileged"]["ee_z"]
    assert (cols.start, cols.stop) == (32, 33) and env.obs["privileged"].shape == (2, 33)
    torch.testing.assert_close(env.obs["privileged"][:, 32], env.robot.ee_pos_w[:, 2] - 0.5)
    with pytest.raises(ValueError, match="has no parameter 'ofset'; valid: \\['offset'\\]"):
        make_env(n=1, overrides=["env.observations.groups.privileged.ee_z={func: 'my_obs:ee_height_above', "
                                 "params: {ofset: 0.5}}"])
    with pytest.raises(ValueError, match="closest: \\['joint_vel'"):
        make_env(n=1, overrides=["env.observations.groups.policy.joint_vl={}"])


def test_physics_settings_reach_the_model_and_the_control_period():
    env = make_env(n=1, overrides=["env.sim.timestep=0.004", "env.sim.decimation=5", "env.sim.solver=cg",
                                   "env.sim.iterations=20", "env.sim.tolerance=1e-5"])
    opt = env.scene.model.opt
    assert (opt.timestep, opt.iterations, opt.tolerance) == (0.004, 20, 1e-5) and opt.solver == 1  # mjSOL_CG
    assert env.step_dt == pytest.approx(0.02) and env.max_episode_length == 1000
    nominal = make_env(n=1).scene.model.opt
    assert (nominal.timestep, nominal.iterations, nominal.solver) == (0.0025, 100, 2)  # the MJCF's: Newton
    with pytest.raises(ValueError, match="env.sim.timestep must be > 0"):
        make_env(n=1, overrides=["env.sim.timestep=0"])


def test_a_reset_rereads_only_the_reset_envs_and_the_state_equals_a_full_read():
    """Stage 7 reads the reset envs' rows only (PhysicsState.rows / RobotData.with_rows): after steps with
    resets, every field of env.robot equals a fresh read of the whole backend state."""
    env = make_env(n=6)
    gen = torch.Generator().manual_seed(0)
    resets = 0
    for _ in range(40):
        _, _, _, terminated, time_out, _ = env.step(3.0 * torch.randn(6, 18, generator=gen))  # flailing: falls
        resets += int((terminated | time_out).sum())
        full = env.scene.read(env.backend.state)
        for name, value in vars(env.robot).items():
            torch.testing.assert_close(value, getattr(full, name), rtol=0, atol=0, msg=name)
    assert resets > 0
