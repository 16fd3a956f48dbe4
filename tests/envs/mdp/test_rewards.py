"""Reward terms against hand-computed values on constructed states; the manager's sums and scales."""

import math
from types import SimpleNamespace as NS

import pytest
import torch

from envs import lie
from envs.env_cfg import RewardChangeCfg, RewardGroupCfg, RewardTermCfg
from envs.mdp import rewards as R
from envs.mdp.reward_manager import RewardManager

DT = 0.02
JOINT_IDS = {"arm": torch.arange(6), "legs": torch.arange(6, 18)}  # the selections of a 6-DoF arm + 12 leg joints


def make_env(**over):
    """A constructed state for 2 envs: every quantity a term reads, with simple known values."""
    n = 2
    z3 = lambda: torch.zeros(n, 3)  # noqa: E731
    unit = torch.tensor([[1.0, 0, 0, 0]] * n)
    robot = NS(
        base_lin_vel_b=torch.tensor([[0.1, 0.1, 0.3], [0.0, 0.0, 0.0]]),
        base_ang_vel_b=torch.tensor([[0.2, -0.1, 0.5], [0.0, 0.0, 0.0]]),
        base_quat_w=torch.cat([lie.quat_from_euler_xyz(torch.tensor([0.1]), torch.tensor([-0.2]), torch.tensor([1.0])),
                               unit[:1]]),
        base_height=torch.tensor([0.438, 0.538]),
        robot_contact_force=torch.tensor([[0.0, 5.0, 0.5, 2.0, 0, 0, 0, 0, 0], [0.0] * 9]),
        arm_contact_force=torch.tensor([[3.0, 0.0, 0.0, 1.5], [0.0] * 4]),
        joint_torque=torch.cat([torch.full((n, 6), 2.0), torch.full((n, 12), 1.5)], dim=1),
        joint_vel=torch.cat([torch.full((n, 6), 0.5), torch.full((n, 12), 0.25)], dim=1),
        ee_pos_t=torch.tensor([[0.51, 0.0, 0.3], [0.5, 0.0, 0.3]]),
        ee_quat_t=unit.clone(),
        foot_force_w=torch.zeros(n, 4, 3),
        foot_height=torch.zeros(n, 4),
        foot_vel_w=z3().unsqueeze(1).repeat(1, 4, 1),
    )
    buffers = NS(
        actions=torch.cat([torch.full((n, 6), 0.3), torch.full((n, 12), 0.1)], dim=1),
        prev_actions=torch.zeros(n, 18),
        prev_ee_pos_t=torch.tensor([[0.5, 0.0, 0.3], [0.5, 0.0, 0.3]]),
        prev_ee_quat_t=unit.clone(),
        waypoint_pos_t=torch.tensor([[0.512, 0.0, 0.3], [0.5, 0.0, 0.3]]),
        prev_waypoint_pos_t=torch.tensor([[0.5, 0.0, 0.3], [0.5, 0.0, 0.3]]),
        last_air_time=torch.tensor([[0.2, 0.4, 0.6, 0.4], [0.0] * 4]),
        last_contact_time=torch.tensor([[1.0, 0.3, 1.0, 0.3], [0.1, 0.2, 0.3, 0.4]]),
        first_contact=torch.tensor([[True, False, True, False], [False] * 4]),
    )
    commands = NS(
        base_velocity=NS(command=torch.tensor([[0.2, -0.1, 0.3], [0.0, 0.0, 0.0]])),
        ee=NS(lin_vel=torch.tensor([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]),
              ang_vel=torch.tensor([[0.0, 0.0, 5.0], [0.0, 0.0, 0.0]])),
        gait=NS(desired_contact=torch.ones(n, 4), swing_height=torch.zeros(n, 4),
                stepping=torch.tensor([True, False])),
    )
    randomized = NS(push_age=torch.tensor([1e9, 1e9]))  # [s] since the last push: none yet
    env = NS(robot=robot, buffers=buffers, commands=commands, randomized=randomized,
             terminated=torch.tensor([False, True]),
             step_dt=DT, scene=NS(robot=NS(nominal_base_height=0.538), joint_ids=JOINT_IDS.__getitem__))
    for k, v in over.items():
        setattr(env, k, v)
    return env


E = math.exp


# every kernel width and threshold given differs from its function's default (a term that ignored it would fail)
@pytest.mark.parametrize("term, params, expected", [
    # (0.2-0.1)^2 + (-0.1-0.1)^2 = 0.05
    ("base_lin_vel_xy_exp", {"s": 0.2}, [E(-0.05 / 0.2), 1.0]),
    ("base_ang_vel_z_exp", {"s": 0.1}, [E(-(0.3 - 0.5) ** 2 / 0.1), 1.0]),
    ("base_height_exp", {"s": 0.2}, [E(-0.01 / 0.2), 1.0]),
    # a target instead of the nominal 0.538 m: torsos at 0.438 and 0.538 are 0.062 and 0.038 m from 0.5
    ("base_height_exp", {"s": 0.2, "target": 0.5}, [E(-0.062 ** 2 / 0.2), E(-0.038 ** 2 / 0.2)]),
    # torso at 0.438 and 0.538 m: 0.062 m below 0.5, and above it
    ("base_height_deficit_l2", {"target": 0.5}, [0.062 ** 2, 0.0]),
    ("base_roll_pitch_exp", {"s": 0.2}, [E(-(0.01 + 0.04) / 0.2), 1.0]),
    ("base_lin_vel_z_exp", {"s": 0.3}, [E(-0.09 / 0.3), 1.0]),
    ("base_ang_vel_xy_exp", {"s": 0.1}, [E(-(0.04 + 0.01) / 0.1), 1.0]),
    ("is_alive", {}, [1.0, 0.0]),
    ("is_terminated", {}, [0.0, 1.0]),
    # contact forces 5.0, 0.5, 2.0: one above 3 N (two above 1 N)
    ("undesired_robot_contacts", {"threshold": 3.0}, [1.0, 0.0]),
    ("leg_action_rate_exp", {"s": 0.2}, [E(-12 * 0.01 / 0.2)] * 2),
    # sum of squared leg torques 12 x 1.5^2 = 27 (|tau| would give 18)
    ("leg_torque_exp", {"s": 20.0}, [E(-27 / 20)] * 2),
    ("leg_joint_vel_exp", {"s": 2.0}, [E(-12 * 0.0625 / 2)] * 2),
    # predicted = 0.5 + 1.0 * 0.02 = 0.52 -> error 0.01
    ("ee_pos_exp", {"s": 0.01}, [E(-1e-4 / 0.01), 1.0]),
    # arm contact forces 3.0, 1.5: one above 2 N
    ("undesired_arm_contacts", {"threshold": 2.0}, [1.0, 0.0]),
    ("arm_action_rate_exp", {"s": 0.25}, [E(-6 * 0.09 / 0.25)] * 2),
    ("arm_torque_exp", {"s": 20.0}, [E(-24 / 20)] * 2),
    ("arm_joint_vel_exp", {"s": 2.0}, [E(-1.5 / 2)] * 2),
    # env 0: unbiased Var([0.2, 0.4, 0.4, 0.4]) (0.6 clipped to 0.4) = 0.03 / 3, plus Var of the contact times
    # [1.0, 0.3, 1.0, 0.3] clipped to [0.4, 0.3, 0.4, 0.3] = 0.01 / 3; env 1: air times all 0, contact times
    # [0.1, 0.2, 0.3, 0.4] -> 0.05 / 3
    ("feet_air_time_variance", {"max_time": 0.4}, [0.04 / 3, 0.05 / 3]),
    # env 0 landed LF (0.2 s) and RF (0.6 s); env 1's gait does not step
    ("feet_air_time", {}, [0.8, 0.0]),
])
def test_term_values(term, params, expected):
    value = getattr(R, term)(make_env(), **params)
    torch.testing.assert_close(value, torch.tensor(expected, dtype=torch.float32), rtol=1e-5, atol=1e-6)


def test_ee_orient_exp_scores_the_measured_rotation_against_the_twist_prediction():
    """Env 0: predicted orientation boxplus(identity, omega dt) = 0.1 rad about z (5 rad/s x 0.02 s), measured 0.04 rad
    about z -> error 0.06 rad, exp(-0.0036 / 0.02) (a prediction with omega's sign flipped would be 0.14 rad off);
    env 1: no twist, no motion -> 1."""
    env = make_env()
    env.robot.ee_quat_t = torch.cat([lie.quat_from_euler_xyz(torch.tensor([0.0]), torch.tensor([0.0]),
                                                             torch.tensor([0.04])), env.robot.ee_quat_t[1:]])
    value = R.ee_orient_exp(env, s=0.02)
    torch.testing.assert_close(value, torch.tensor([E(-0.0036 / 0.02), 1.0]), rtol=1e-4, atol=1e-6)


def test_ee_path_vel_exp():
    """Env 0: the EE moved 0.01 m in 0.02 s (0.5 m/s), the path 0.012 m (0.6 m/s) -> |e_v| = 0.1 m/s,
    exp(-0.01 / 0.01); env 1: neither moved -> 1. (Float32 differences of positions near 0.5 m: ~1e-5
    relative.)"""
    value = R.ee_path_vel_exp(make_env(), s=0.01)
    torch.testing.assert_close(value, torch.tensor([E(-1.0), 1.0]), rtol=1e-4, atol=1e-6)


def test_feet_contact_schedule():
    env = make_env()
    # env 0: LF swings (C=0) at the desired height 0.05 with no force -> 1 * 1;
    #        RF stands, loaded (F_z = 50 N) and slipping at 0.1 m/s in x -> exp(-0.01/0.01);
    #        LH stands unloaded -> 0; RH stands loaded, no slip -> 1
    env.commands.gait.desired_contact = torch.tensor([[0.0, 1.0, 1.0, 1.0], [1.0] * 4])
    env.commands.gait.swing_height = torch.tensor([[0.05, 0.0, 0.0, 0.0], [0.0] * 4])
    env.robot.foot_height = torch.tensor([[0.05, 0.0, 0.0, 0.0], [0.0] * 4])
    env.robot.foot_force_w = torch.zeros(2, 4, 3)
    env.robot.foot_force_w[0, 2, 2] = 50.0
    env.robot.foot_force_w[0, 3, 2] = 50.0
    env.robot.foot_vel_w = torch.zeros(2, 4, 3)
    env.robot.foot_vel_w[0, 2, 0] = 0.1
    value = R.feet_contact_schedule(env, s_force=1.0, s_height=0.05, s_slip=0.01, threshold=1.0)
    torch.testing.assert_close(value, torch.tensor([1.0 + E(-1.0) + 1.0, 0.0]))
    # a swinging foot that is loaded earns nothing
    env.robot.foot_force_w[0, 0, 2] = 3.0
    value = R.feet_contact_schedule(env, s_force=1.0, s_height=0.05, s_slip=0.01, threshold=1.0)
    torch.testing.assert_close(value[0], torch.tensor(E(-9.0) + E(-1.0) + 1.0))


def test_a_pushed_standing_env_is_off_its_contact_schedule_for_free_after_push_seconds():
    """Env 0 walks (its gait steps), env 1 stands; both have four loaded, still feet (4 stance rewards of 1).
    Pushed 0.1 s ago with free_after_push 0.5 s, the standing env's schedule is 0, the walking env's unchanged;
    0.6 s after the push, or with free_after_push 0 (the default), both count."""
    env = make_env()
    env.robot.foot_force_w[..., 2] = 50.0
    schedule = lambda **kw: R.feet_contact_schedule(env, s_force=1.0, s_height=0.05, s_slip=0.01, **kw)  # noqa: E731
    env.randomized.push_age = torch.tensor([0.1, 0.1])
    torch.testing.assert_close(schedule(free_after_push=0.5), torch.tensor([4.0, 0.0]))
    torch.testing.assert_close(schedule(), torch.tensor([4.0, 4.0]))
    env.randomized.push_age = torch.tensor([0.6, 0.6])
    torch.testing.assert_close(schedule(free_after_push=0.5), torch.tensor([4.0, 4.0]))


def test_air_time_variance_stepping_only_leaves_the_standing_env_out():
    """Env 0 walks, env 1 stands: with stepping_only the standing env's variance is 0. Env 0 at max_time 0.5: air
    times [0.2, 0.4, 0.5, 0.4] (0.6 clipped) -> 0.0475 / 3, contact times [0.5, 0.3, 0.5, 0.3] -> 0.04 / 3."""
    value = R.feet_air_time_variance(make_env(), max_time=0.5, stepping_only=True)
    torch.testing.assert_close(value, torch.tensor([0.0875 / 3, 0.0]))


def test_feet_swing_height_exp_scores_the_swing_feet_alone():
    """Env 0: LF swings 0.02 m high under a 0.08 m command with no force -> exp(-0.0036 / 0.002) = exp(-1.8);
    RF swings at the command but carries 2 N -> exp(-4 / 1) exp(0) = exp(-4); LH, RH stand (C = 1) -> 0 whatever
    they do. Env 1: all feet stand -> 0."""
    env = make_env()
    env.commands.gait.desired_contact = torch.tensor([[0.0, 0.0, 1.0, 1.0], [1.0] * 4])
    env.commands.gait.swing_height = torch.tensor([[0.08, 0.08, 0.0, 0.0], [0.0] * 4])
    env.robot.foot_height = torch.tensor([[0.02, 0.08, 0.3, 0.0], [0.0] * 4])
    env.robot.foot_force_w = torch.zeros(2, 4, 3)
    env.robot.foot_force_w[0, 1, 2] = 2.0
    env.robot.foot_force_w[0, 3, 2] = 50.0
    value = R.feet_swing_height_exp(env, s_height=0.002, s_force=1.0)
    torch.testing.assert_close(value, torch.tensor([E(-1.8) + E(-4.0), 0.0]))


def groups_cfg(loco_scale=1.0, mani_scale=1.0):
    return {
        "loco": RewardGroupCfg(terms={"is_alive": RewardTermCfg(weight=0.5),
                                      "base_lin_vel_xy_exp": RewardTermCfg(weight=2.0, params={"s": 0.1})},
                               scale=loco_scale),
        "mani": RewardGroupCfg(terms={"ee_pos_exp": RewardTermCfg(weight=5.0, params={"s": 0.005})},
                               scale=mani_scale),
    }


def test_manager_sums_weights_dt_and_scales_only_their_group():
    env = make_env()
    base = RewardManager(groups_cfg(), DT, 2, torch.device("cpu"))
    total, groups = base.compute(env)
    loco = 0.5 * torch.tensor([1.0, 0.0]) + 2.0 * torch.tensor([E(-0.5), 1.0])
    mani = 5.0 * torch.tensor([E(-0.02), 1.0])
    torch.testing.assert_close(groups, torch.stack([loco, mani], dim=1) * DT)
    torch.testing.assert_close(total, (loco + mani) * DT)  # by hand: env 0 0.5 + 2 e^-0.5 + 5 e^-0.02, x dt
    scaled = RewardManager(groups_cfg(loco_scale=5.0), DT, 2, torch.device("cpu"))
    _, groups5 = scaled.compute(env)
    torch.testing.assert_close(groups5[:, 0], 5.0 * groups[:, 0])
    torch.testing.assert_close(groups5[:, 1], groups[:, 1])
    log = base.reset(torch.tensor([0, 1]))
    assert set(log) == {"reward/loco/is_alive", "reward/loco/base_lin_vel_xy_exp", "reward/mani/ee_pos_exp"}
    assert log["reward/loco/is_alive"].item() == pytest.approx(0.5 * DT * 0.5)
    assert base.episode_sums.abs().sum() == 0


def test_a_term_of_weight_zero_is_not_evaluated_until_a_change_weights_it(monkeypatch):
    calls = []

    def is_alive(env):
        calls.append(1)
        return torch.tensor([1.0, 0.0])

    is_alive.__module__ = R.__name__  # a term function of envs.mdp.rewards, as the resolver requires
    monkeypatch.setattr(R, "is_alive", is_alive)
    cfg = groups_cfg()
    cfg["loco"].terms["is_alive"] = RewardTermCfg(weight=0.0)
    manager, env = RewardManager(cfg, DT, 2, torch.device("cpu")), make_env()
    total, _ = manager.compute(env)
    assert calls == []
    torch.testing.assert_close(total, (2.0 * torch.tensor([E(-0.5), 1.0]) + 5.0 * torch.tensor([E(-0.02), 1.0])) * DT)
    manager.apply([RewardChangeCfg(iteration=0, term="loco/is_alive", weight=0.5)])
    _, groups = manager.compute(env)
    assert calls == [1]
    torch.testing.assert_close(groups[:, 0], (0.5 * torch.tensor([1.0, 0.0]) + 2.0 * torch.tensor([E(-0.5), 1.0])) * DT)


def test_manager_rejects_unknown_terms_and_params():
    bad = {"loco": RewardGroupCfg(terms={"base_lin_vel_xy": RewardTermCfg(weight=1.0)})}
    with pytest.raises(ValueError, match="base_lin_vel_xy_exp"):
        RewardManager(bad, DT, 2, torch.device("cpu"))
    bad = {"loco": RewardGroupCfg(terms={"is_alive": RewardTermCfg(weight=1.0, params={"s": 1.0})})}
    with pytest.raises(ValueError, match="has no parameter 's'"):
        RewardManager(bad, DT, 2, torch.device("cpu"))


def test_invalid_envs_get_zero():
    manager = RewardManager(groups_cfg(), DT, 2, torch.device("cpu"))
    total, _ = manager.compute(make_env(), valid=torch.tensor([True, False]))
    assert total[1] == 0 and total[0] != 0


def test_arm_joint_limits_counts_the_distance_past_the_soft_limits():
    # DynaArm q5 in (-1.82, 1.82): soft upper 0.95 * 1.82 = 1.729 -> 1.82 is 0.091 past it;
    # q6 in (-1.57, 4.71): middle 1.57, soft lower 1.57 - 0.95 * 3.14 = -1.413 -> -1.57 is 0.157 past it
    from robots.anymal_d_arm import ARM_LIMITS, DEFAULT_ARM_POS

    lo, hi = torch.tensor(ARM_LIMITS).T
    q = torch.tensor([[0.0, 0.0, 1.0, 0.0, 1.82, -1.57], list(DEFAULT_ARM_POS)])
    env = make_env(scene=NS(joint_lower=lo, joint_upper=hi, joint_ids=JOINT_IDS.__getitem__))
    env.robot.joint_pos = torch.cat([q, torch.zeros(2, 12)], dim=1)
    value = R.arm_joint_limits(env, soft_ratio=0.95)
    torch.testing.assert_close(value, torch.tensor([0.091 + 0.157, 0.0]), rtol=1e-4, atol=1e-5)


def test_action_out_of_range_counts_the_actions_beyond_the_clamp():
    # sigma_a 2: the clamp is |a| <= 2; arm actions (2.0, -3.0, 0.5, 5.0, -2.2, 0) are 0, 0.5, 0, 1.5, 0.1, 0
    # sigma_a past it (|a| / 2 - 1); the legs' large actions do not count
    env = make_env()
    env.action = NS(sigma=2.0, clamp=torch.ones(18))
    arm = torch.tensor([[2.0, -3.0, 0.5, 5.0, -2.2, 0.0], [0.0] * 6])
    env.buffers.actions = torch.cat([arm, torch.full((2, 12), 9.0)], dim=1)
    torch.testing.assert_close(R.action_out_of_range(env), torch.tensor([0.5 + 1.5 + 0.1, 0.0]))
    legs = R.action_out_of_range(env, joints="legs")
    torch.testing.assert_close(legs, torch.tensor([12 * 3.5, 12 * 3.5]))
    # a joint's own clamp c: max(0, |a| / sigma_a - c); the second arm joint at c 2 (|a| / 2 = 1.5: inside), the
    # fourth at c 0.25 (2.5 - 0.25 = 2.25), the third at c 0.1 (0.25 - 0.1 = 0.15): 0 + 0.15 + 2.25 + 0.1 (with c 1
    # everywhere it would be 2.1)
    env.action.clamp[1], env.action.clamp[2], env.action.clamp[3] = 2.0, 0.1, 0.25
    torch.testing.assert_close(R.action_out_of_range(env), torch.tensor([0.15 + 2.25 + 0.1, 0.0]))


def test_reward_changes_by_iteration_set_weights_and_params_later_ones_win_and_revert():
    from envs.env_cfg import CurriculumCfg, RewardChangeCfg, TerrainCfg
    from envs.mdp.curriculum import CurriculumManager
    cpu = torch.device("cpu")
    changes = (RewardChangeCfg(iteration=20, term="loco/base_lin_vel_xy_exp", params={"s": 0.5}),
               RewardChangeCfg(iteration=10, term="loco/base_lin_vel_xy_exp", weight=4.0, params={"s": 0.05}),
               RewardChangeCfg(iteration=10, term="mani/ee_pos_exp", weight=0.0))
    curriculum = CurriculumManager(CurriculumCfg(reward_changes=changes), TerrainCfg(), 1, 1, 2, torch.Generator(), cpu)
    manager, env = RewardManager(groups_cfg(), DT, 2, cpu), make_env()

    def groups_at(iteration):
        curriculum.set_iteration(iteration)
        manager.apply(curriculum.active_reward_changes())
        return manager.compute(env)[1] / DT

    alive = 0.5 * torch.tensor([1.0, 0.0])  # |v_xy error|^2 = 0.05 (env 0), 0 (env 1)
    configured = torch.stack([alive + 2.0 * torch.tensor([E(-0.5), 1.0]), 5.0 * torch.tensor([E(-0.02), 1.0])], 1)
    torch.testing.assert_close(groups_at(9), configured)
    torch.testing.assert_close(groups_at(10), torch.stack([alive + 4.0 * torch.tensor([E(-1.0), 1.0]), torch.zeros(2)], 1))
    # iteration 20: s 0.5 from the later change, weight 4 still from iteration 10
    torch.testing.assert_close(groups_at(25), torch.stack([alive + 4.0 * torch.tensor([E(-0.1), 1.0]), torch.zeros(2)], 1))
    torch.testing.assert_close(groups_at(0), configured)
    with pytest.raises(ValueError, match="closest: \\['loco/base_lin_vel_xy_exp'"):
        manager.apply([RewardChangeCfg(iteration=0, term="loco/base_lin_vel_xy")])
    with pytest.raises(ValueError, match="has no parameter 'sigma'"):
        manager.apply([RewardChangeCfg(iteration=0, term="mani/ee_pos_exp", params={"sigma": 1.0})])
