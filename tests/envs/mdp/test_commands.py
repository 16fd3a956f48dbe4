"""Commands: goal sampling geometry, reference orientation, waypoints, twist, frames, gaits, base velocity."""

import math
from types import SimpleNamespace as NS

import pytest
import torch

from envs import lie
from envs.env_cfg import BaseVelocityCfg, CommandsCfg, EeCommandCfg, GaitCfg
from envs.mdp.commands import CommandManager, GaitCommand
from envs.mdp.commands.base_velocity import BaseVelocityCommand
from envs.mdp.commands.ee_trajectory import (
    EeTrajectoryCommand, perturb_orientation, reference_orientation, sample_goal_positions, twist_command, waypoint)

CFG = EeCommandCfg()
SHOULDER = torch.tensor([0.1425, 0.0, 0.3015])
GROUND = -0.538
DT = 0.02
FEET = ("LF", "LH", "RF", "RH")


def gen(seed=0):
    return torch.Generator().manual_seed(seed)


def test_goals_in_sphere_outside_cuboid_above_ground():
    goals = sample_goal_positions(20000, CFG, SHOULDER, GROUND, gen())
    assert ((goals - SHOULDER).norm(dim=-1) <= CFG.sphere_radius + 1e-6).all()
    lo, hi = torch.tensor(CFG.reject_box_min), torch.tensor(CFG.reject_box_max)
    assert not ((goals > lo) & (goals < hi)).all(dim=-1).any()
    assert (goals[:, 2] > GROUND + CFG.min_goal_height).all()
    # the ball is covered: goals reach close to its surface in every direction
    assert (goals - SHOULDER).norm(dim=-1).max() > 0.98
    assert goals[:, 0].min() < -0.7 and goals[:, 0].max() > 1.0 and goals[:, 2].max() > 1.2


def test_near_goals_around_the_ee_and_the_paper_stream_kept():
    import dataclasses

    n = 4000
    ee = SHOULDER + torch.tensor([0.5, 0.1, -0.2])  # inside the ball, in front of the cuboid
    ee_n = ee.expand(n, 3)
    near_cfg = dataclasses.replace(CFG, near_goal_fraction=0.5, near_goal_distance=0.3)
    goals = sample_goal_positions(n, near_cfg, SHOULDER, GROUND, gen(3), ee_pos_t=ee_n)
    d = (goals - ee).norm(dim=-1)
    # whole-ball goals are within 0.3 m of this EE with probability at most (0.3 / 1)^3 = 0.027: the share
    # within 0.3 m is the near fraction 0.5 (a near draw that falls back stays at the EE) plus at most 0.5 x 0.027
    share = (d <= 0.3 + 1e-6).float().mean()
    assert 0.47 < share < 0.53
    assert ((goals - SHOULDER).norm(dim=-1) <= CFG.sphere_radius + 1e-6).all()
    lo, hi = torch.tensor(CFG.reject_box_min), torch.tensor(CFG.reject_box_max)
    assert not ((goals > lo) & (goals < hi)).all(dim=-1).any()
    # uniform in the small ball: the median distance of a near goal is 0.3 x 0.5^(1/3) = 0.238 m
    near = d[d <= 0.3]
    assert abs(float(near.median()) - 0.3 * 0.5 ** (1 / 3)) < 0.01
    # fraction 0 draws exactly the paper's goals (the same random stream), with or without an EE given
    torch.testing.assert_close(sample_goal_positions(50, CFG, SHOULDER, GROUND, gen(4), ee_pos_t=ee_n[:50]),
                               sample_goal_positions(50, CFG, SHOULDER, GROUND, gen(4)))
    with pytest.raises(ValueError, match="near_goal_fraction"):
        EeCommandCfg(near_goal_fraction=1.5)


def test_reference_orientation_axes():
    goals = sample_goal_positions(500, CFG, SHOULDER, GROUND, gen(1))
    rot = lie.matrix_from_quat(reference_orientation(goals))
    x, y, z = rot[..., 0], rot[..., 1], rot[..., 2]
    torch.testing.assert_close(z, lie.normalize(goals))  # z along torso -> goal
    down = torch.tensor([0.0, 0.0, -1.0]).expand_as(z)
    x_expected = lie.normalize(down - (down * z).sum(-1, keepdim=True) * z)  # gravity made orthogonal to z
    torch.testing.assert_close(x, x_expected, atol=1e-5, rtol=0)
    torch.testing.assert_close(torch.cross(z, x, dim=-1), y, atol=1e-5, rtol=0)
    # a goal straight above the torso falls back to the forward axis
    up = reference_orientation(torch.tensor([[0.0, 0.0, 1.0]]))
    torch.testing.assert_close(lie.matrix_from_quat(up)[0, :, 0], torch.tensor([1.0, 0.0, 0.0]), atol=1e-6, rtol=0)


def test_perturbation_bounded_about_each_axis():
    q = reference_orientation(torch.tensor([[0.5, 0.2, 0.3]])).repeat(2000, 1)
    p = perturb_orientation(q, math.pi / 4, gen(2))
    # the relative rotation in the frame's own axes is Rx(a) Ry(b) Rz(c) with |a|, |b|, |c| <= pi/4
    rel = lie.quat_mul(lie.quat_conj(q), p)
    w, x, y, z = rel.unbind(-1)  # extract the XYZ (intrinsic) angles: R = Rx Ry Rz
    b = torch.asin((2 * (w * y + x * z)).clamp(-1, 1))
    a = torch.atan2(2 * (w * x - y * z), 1 - 2 * (x * x + y * y))
    c = torch.atan2(2 * (w * z - x * y), 1 - 2 * (y * y + z * z))
    for angle in (a, b, c):
        assert angle.abs().max() <= math.pi / 4 + 1e-5 and angle.abs().max() > 0.7
    torch.testing.assert_close(perturb_orientation(q[:3], 0.0, gen()), q[:3])


def test_waypoints_start_and_goal():
    start_pos, goal_pos = torch.tensor([[0.1, 0.2, 0.3]]), torch.tensor([[0.6, -0.2, 0.1]])
    start_q = lie.so3_exp(torch.tensor([[0.1, 0.2, 0.3]]))
    goal_q = lie.so3_exp(torch.tensor([[-0.4, 0.5, 1.0]]))
    p0, q0 = waypoint(start_pos, start_q, goal_pos, goal_q, torch.tensor([0.0]))
    p1, q1 = waypoint(start_pos, start_q, goal_pos, goal_q, torch.tensor([1.0]))
    torch.testing.assert_close(p0, start_pos)
    torch.testing.assert_close(p1, goal_pos)
    assert lie.quat_angle(q0, start_q).item() < 1e-5 and lie.quat_angle(q1, goal_q).item() < 1e-5
    ph, _ = waypoint(start_pos, start_q, goal_pos, goal_q, torch.tensor([0.5]))
    torch.testing.assert_close(ph, 0.5 * (start_pos + goal_pos))


def test_twist_for_one_step_reaches_the_waypoint():
    ee_pos, wp_pos = torch.tensor([[0.5, 0.1, 0.2]]), torch.tensor([[0.505, 0.098, 0.201]])
    ee_q = lie.so3_exp(torch.tensor([[0.3, -0.2, 0.1]]))
    wp_q = lie.boxplus(ee_q, torch.tensor([[0.01, 0.02, -0.005]]))
    v, w = twist_command(wp_pos, wp_q, ee_pos, ee_q, DT)
    torch.testing.assert_close(ee_pos + v * DT, wp_pos)
    assert lie.quat_angle(lie.boxplus(ee_q, w * DT), wp_q).item() < 1e-5
    torch.testing.assert_close(v, (wp_pos - ee_pos) / DT)
    # saturated: same direction, limited norm; a short step is untouched
    far = ee_pos + torch.tensor([[0.1, 0.0, 0.0]])
    v_sat, w_sat = twist_command(far, wp_q, ee_pos, ee_q, DT, max_lin=1.5, max_ang=3.0)
    torch.testing.assert_close(v_sat, torch.tensor([[1.5, 0.0, 0.0]]))
    torch.testing.assert_close(w_sat, w)  # |w| = 1.15 rad/s < 3


def _robot(n, base_quat, base_z=0.6, task_z=0.538):
    yaw = lie.yaw_quat(base_quat)
    return NS(base_quat_w=base_quat, roll_pitch_quat=lie.quat_mul(lie.quat_conj(yaw), base_quat),
              base_pos_w=torch.tensor([[0.0, 0.0, base_z]]).repeat(n, 1),
              task_origin_w=torch.tensor([[0.0, 0.0, task_z]]).repeat(n, 1),
              ee_pos_t=torch.tensor([[0.5, 0.0, 0.4]]).repeat(n, 1), ee_quat_t=torch.tensor([[1.0, 0, 0, 0]]).repeat(n, 1))


def test_same_command_in_base_and_control_frame_differs_by_roll_and_pitch():
    n = 2
    roll, pitch, yaw = torch.tensor([0.2, 0.2]), torch.tensor([-0.3, -0.3]), torch.tensor([1.1, 1.1])
    base_quat = lie.quat_from_euler_xyz(roll, pitch, yaw)
    robot = _robot(n, base_quat)
    manager = CommandManager(CommandsCfg(), FEET, n, SHOULDER, 0.538, DT, gen())
    manager.reset(torch.arange(n), robot)
    manager.step(robot, torch.ones(n, dtype=torch.bool), torch.zeros(n, dtype=torch.bool))
    for name in ("lin_vel", "ang_vel", "goal_pos", "goal_quat", "waypoint_pos", "waypoint_quat"):  # one command in both
        getattr(manager.ee, name)[1] = getattr(manager.ee, name)[0]
    ee = manager.ee_command_in_frame(robot, torch.tensor([False, True]))  # env 0 in B, env 1 in C
    q_rp = lie.quat_from_euler_xyz(roll[:1], pitch[:1], torch.zeros(1))
    torch.testing.assert_close(ee.lin[1], manager.ee.lin_vel[1])  # C shares T's axes
    for vector in (ee.lin, ee.ang, ee.goal_pos, ee.waypoint_pos):
        torch.testing.assert_close(vector[0], lie.quat_apply_inv(q_rp, vector[1:])[0], atol=1e-5, rtol=1e-5)
    for quat in (ee.goal_quat, ee.waypoint_quat):
        assert lie.quat_angle(quat[0:1], lie.quat_mul(lie.quat_conj(q_rp), quat[1:])).item() < 1e-4
    # a position in C is measured from the torso, which is 0.062 m above the task frame origin
    torch.testing.assert_close(ee.goal_pos[1], manager.ee.goal_pos[1] - torch.tensor([0.0, 0.0, 0.062]))
    torch.testing.assert_close(ee.waypoint_pos[1], manager.ee.waypoint_pos[1] - torch.tensor([0.0, 0.0, 0.062]))
    assert lie.quat_angle(ee.waypoint_quat[1:], manager.ee.waypoint_quat[1:]).item() < 1e-5


def test_waypoint_pose_in_control_frame_by_hand():
    """A torso pitched by 90 deg nose-down, yaw 0: B's x axis is the world's -z, so a waypoint 0.3 m ahead of the
    torso in C (T shifted up 0.062 m) lies at x_B = 0, z_B = 0.3; its identity orientation is Ry(-90 deg) in B."""
    base_quat = lie.quat_from_euler_xyz(torch.zeros(1), torch.tensor([math.pi / 2]), torch.zeros(1))
    robot = _robot(1, base_quat)
    manager = CommandManager(CommandsCfg(), FEET, 1, SHOULDER, 0.538, DT, gen())
    manager.reset(torch.arange(1), robot)
    manager.step(robot, torch.ones(1, dtype=torch.bool), torch.ones(1, dtype=torch.bool))
    manager.ee.waypoint_pos = torch.tensor([[0.3, 0.0, 0.062]])
    manager.ee.waypoint_quat = torch.tensor([[1.0, 0.0, 0.0, 0.0]])
    in_c = manager.ee_command_in_frame(robot, torch.tensor([True]))
    in_b = manager.ee_command_in_frame(robot, torch.tensor([False]))
    torch.testing.assert_close(in_c.waypoint_pos, torch.tensor([[0.3, 0.0, 0.0]]), atol=1e-6, rtol=0)
    torch.testing.assert_close(in_b.waypoint_pos, torch.tensor([[0.0, 0.0, 0.3]]), atol=1e-6, rtol=0)
    half = math.sqrt(0.5)  # Ry(-90 deg) = (cos 45, 0, -sin 45, 0), w >= 0
    torch.testing.assert_close(in_b.waypoint_quat, torch.tensor([[half, 0.0, -half, 0.0]]), atol=1e-6, rtol=0)


def test_trajectory_timing_hold_and_resample():
    n = 3
    cfg = EeCommandCfg(duration_range=(1.0, 1.0), hold_range=(0.5, 0.5), local_fraction=0.0, max_lin_speed=100.0,
                       max_ang_speed=100.0)
    cmd = EeTrajectoryCommand(cfg, n, SHOULDER, GROUND, DT, gen())
    ee_pos, ee_q = torch.tensor([[0.5, 0.0, 0.4]]).repeat(n, 1), torch.tensor([[1.0, 0, 0, 0]]).repeat(n, 1)
    cmd.reset(torch.arange(n), ee_pos, ee_q)
    goal = cmd.goal_pos.clone()
    advance = torch.ones(n, dtype=torch.bool)
    for _ in range(49):  # 0.98 s: the next waypoint is at 1.0 s, i.e. the goal
        cmd.step(advance, ee_pos, ee_q)
    torch.testing.assert_close(cmd.waypoint_pos, goal)
    for _ in range(25):  # holding for 0.5 s
        cmd.step(advance, ee_pos, ee_q)
        torch.testing.assert_close(cmd.goal_pos, goal)
    moved = ee_pos + 0.05  # the EE where the hold ends: the next trajectory starts there, not at the reset's pose
    for _ in range(2):
        cmd.step(advance, moved, ee_q)
    assert (cmd.goal_pos != goal).any(dim=-1).all()  # next goals sampled
    torch.testing.assert_close(cmd.start_pos, moved)  # from the current EE pose


def test_local_trajectories_replan_from_the_current_pose():
    cfg = EeCommandCfg(local_fraction=1.0, duration_range=(2.0, 2.0), max_lin_speed=100.0, max_ang_speed=100.0)
    cmd = EeTrajectoryCommand(cfg, 1, SHOULDER, GROUND, DT, gen())
    ee_pos, ee_q = torch.tensor([[0.5, 0.0, 0.4]]), torch.tensor([[1.0, 0, 0, 0]])
    cmd.reset(torch.arange(1), ee_pos, ee_q)
    moved = ee_pos + 0.1
    cmd.step(torch.ones(1, dtype=torch.bool), moved, ee_q)
    # remaining time 2.0 - 0.02 s: the waypoint is dt / 1.98 of the way from the CURRENT pose to the goal
    torch.testing.assert_close(cmd.waypoint_pos, moved + (DT / 1.98) * (cmd.goal_pos - moved))


def test_gaits_swing_patterns():
    def swings(gait, standing=False, steps=50):
        g = GaitCommand(GaitCfg(gait=gait, frequency=1.0), FEET, 1, DT, gen(), torch.device("cpu"))
        out, heights = [], []
        for _ in range(steps):  # one cycle at 1 Hz
            g.step(torch.ones(1, dtype=torch.bool), torch.tensor([standing]))
            out.append((g.desired_contact[0] == 0).tolist())
            heights.append(g.swing_height[0].clone())
        return out, torch.stack(heights)

    walk, heights = swings("static_walk")
    assert all(sum(s) == 1 for s in walk)  # exactly one foot swings at a time
    order = []
    for s in walk:
        foot = ["LF", "LH", "RF", "RH"][s.index(True)]
        if not order or order[-1] != foot:
            order.append(foot)
    assert " ".join(order * 2).find(" ".join(["LF", "RH", "RF", "LH"])) >= 0  # this cyclic sequence
    assert heights.max().item() == pytest.approx(0.08, abs=1e-3) and heights.min() == 0
    trot, _ = swings("trot")
    for s in trot:
        assert s in ([True, False, False, True], [False, True, True, False])  # LF+RH, then LH+RF
    stand, heights = swings("stand")
    assert not any(any(s) for s in stand) and heights.abs().max() == 0
    walk_standing, _ = swings("static_walk", standing=True)
    assert not any(any(s) for s in walk_standing)


def test_base_velocity_ranges_and_zero_probability():
    cfg = BaseVelocityCfg(zero_probability=0.25)
    cmd = BaseVelocityCommand(cfg, 4000, DT, gen(), torch.device("cpu"))
    cmd.reset(torch.arange(4000))
    assert cmd.command.abs().max() <= 0.25
    assert cmd.is_zero.float().mean().item() == pytest.approx(0.25, abs=0.03)
    assert ((cmd.time_left >= 4.0) & (cmd.time_left <= 8.0)).all()


HEADING_TERM = '''
import math
import torch


class HeadingCommand:
    """A yaw-rate-free heading target: U(-max_angle, max_angle) at reset, held, observed as (cos, sin)."""

    def __init__(self, num_envs, dt, gen, device, max_angle=math.pi):
        self.gen, self.max_angle = gen, max_angle
        self.angle = torch.zeros(num_envs, device=device)
        self.steps = torch.zeros(num_envs, dtype=torch.long, device=device)

    @property
    def command(self):
        return torch.stack((self.angle.cos(), self.angle.sin()), dim=-1)

    def reset(self, ids, robot):
        u = torch.rand(len(ids), generator=self.gen, device=self.angle.device)
        self.angle[ids] = (2 * u - 1) * self.max_angle
        self.steps[ids] = 0

    def step(self, advance, robot):
        self.steps += advance.long()
'''


def test_a_new_command_term_is_one_file_plus_config(tmp_path, monkeypatch):
    """A command class in its own module, configured by overrides only: the manager builds, resets and steps
    it and the policy observes it through the ``command`` observation term, sized from its output."""
    from envs.env import LocoManipEnv
    from envs.tasks import load_task

    (tmp_path / "my_heading.py").write_text(HEADING_TERM)
    monkeypatch.syspath_prepend(str(tmp_path))
    cfg = load_task("anymal_d_arm_fixed", ["env.sim.num_envs=3",
                                           "env.commands.terms.heading={cls: 'my_heading:HeadingCommand', params: {max_angle: 0.5}}",
                                           "env.observations.groups.policy.heading={func: command, params: {term: heading}}"])
    env = LocoManipEnv(cfg.env)
    obs = env.reset()
    term = env.commands.terms["heading"]
    cols = env.observations.slices["policy"]["heading"]
    assert cols.stop - cols.start == 2 and cols.stop == obs["policy"].shape[1]  # appended after the paper's terms
    torch.testing.assert_close(obs["policy"][:, cols], torch.stack((term.angle.cos(), term.angle.sin()), -1))
    assert (term.angle.abs() <= 0.5).all() and (term.angle != 0).all()
    env.step(torch.zeros(3, env.num_actions))
    env.step(torch.zeros(3, env.num_actions))
    assert term.steps.tolist() == [2, 2, 2]
    bad = load_task("anymal_d_arm_fixed", ["env.sim.num_envs=1", "env.commands.terms.x={cls: GaitComand}"])
    with pytest.raises(ValueError, match="closest: \\['GaitCommand'"):
        LocoManipEnv(bad.env)


def test_command_changes_of_the_curriculum_apply_from_their_iteration():
    """curriculum.command_changes: the base command range and the EE goal distance change at iteration 10;
    draws after the change use the new settings; a change of an unknown setting fails at construction."""
    from envs.env import LocoManipEnv
    from envs.tasks import load_task

    changes = ("env.curriculum.command_changes=[{iteration: 10, command: base_velocity, params: "
               "{lin_vel_x: [0.5, 0.5], lin_vel_y: [0.0, 0.0], ang_vel_z: [0.0, 0.0], zero_probability: 0.0}}, "
               "{iteration: 10, command: ee, params: {max_goal_distance: 0.8}}]")
    env = LocoManipEnv(load_task("anymal_d_arm", ["env.sim.num_envs=8", "env.terrain.type=plane", changes]).env)
    env.reset()
    assert env.commands.ee.cfg.max_goal_distance is None and env.commands.base_velocity.cfg.lin_vel_x == (-0.25, 0.25)
    env.set_iteration(10)
    assert env.commands.ee.cfg.max_goal_distance == 0.8
    env.reset()  # new draws
    torch.testing.assert_close(env.commands.base_velocity.command, torch.tensor([[0.5, 0.0, 0.0]]).expand(8, 3))
    env.set_iteration(9)  # before the change (e.g. a resume from earlier): the configured settings again
    assert env.commands.base_velocity.cfg.lin_vel_x == (-0.25, 0.25)
    bad = "env.curriculum.command_changes=[{iteration: 5, command: ee, params: {max_goal_distanse: 0.8}}]"
    with pytest.raises(Exception, match="max_goal_distanse.*max_goal_distance"):
        LocoManipEnv(load_task("anymal_d_arm_stand", ["env.sim.num_envs=2", bad]).env)
