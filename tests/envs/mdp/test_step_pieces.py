"""The pieces of the env step that were only exercised end to end, each against hand-worked numbers on
constructed inputs: the action mapping and the contact and air-time timers over time (the termination and
randomization terms: test_terminations.py, test_randomization.py)."""

from types import SimpleNamespace as NS

import pytest
import torch

from envs.env_cfg import ActionsCfg
from envs.mdp.actions import JointOffsetAction
from envs.mdp.buffers import MdpBuffers

DT = 0.02


def test_action_mapping_scales_clamps_and_clips_to_the_joint_limits():
    # 3 joints, joint 1 is the "arm": q_target = clip(q + s clamp(a / sigma, -1, 1), lo, hi)
    cfg = ActionsCfg(sigma=2.0, arm_scale=0.5, leg_scale=0.75)
    lower, upper = torch.tensor([-1.0, -1.0, -0.2]), torch.tensor([1.0, 1.0, 0.2])
    mapping = JointOffsetAction(cfg, torch.tensor([1]), lower, upper)
    q = torch.tensor([[0.1, 0.2, 0.0]])
    a = torch.tensor([[1.0, -6.0, 1.0]])  # a / sigma = 0.5, -3 (clamped to -1), 0.5
    expected = torch.tensor([[0.1 + 0.75 * 0.5, 0.2 - 0.5, 0.2]])  # the last one clipped from 0.375 to 0.2
    torch.testing.assert_close(mapping.targets(a, q), expected)
    # the inverse, for controllers that compute targets: a = sigma clamp((q* - q) / s, -1, 1)
    wanted = torch.tensor([[0.4, -0.1, 0.15]])  # offsets 0.3 (leg), -0.3 (arm), 0.15 (leg)
    a = mapping.actions_for(wanted, q)
    torch.testing.assert_close(a, torch.tensor([[2.0 * 0.3 / 0.75, 2.0 * -0.3 / 0.5, 2.0 * 0.15 / 0.75]]))
    torch.testing.assert_close(mapping.targets(a, q), wanted)
    far = mapping.actions_for(torch.tensor([[1.0, 1.0, 0.0]]), q)  # offsets 0.9 > 0.75 and 0.8 > 0.5: clamped
    torch.testing.assert_close(far, torch.tensor([[2.0, 2.0, 0.0]]))
    torch.testing.assert_close(mapping.targets(far, q), torch.tensor([[0.1 + 0.75, 0.2 + 0.5, 0.0]]))



def test_action_mapping_clamps_each_joint_at_its_own_clamp():
    # c = (2, 1, 0.5), sigma 1, scales 0.75 / 0.5 (arm) / 0.75: a = 1.5 moves joint 0 by 0.75 x 1.5 = 1.125 (inside
    # c 2), joint 1 by 0.5 x 1 (clamped at 1), joint 2 by 0.75 x 0.5 (clamped at 0.5); inside [-1, 1] nothing changes
    cfg = ActionsCfg(sigma=1.0, arm_scale=0.5, leg_scale=0.75)
    lower, upper = torch.full((3,), -3.0), torch.full((3,), 3.0)
    mapping = JointOffsetAction(cfg, torch.tensor([1]), lower, upper, clamp=[2.0, 1.0, 0.5])
    q = torch.zeros(1, 3)
    torch.testing.assert_close(mapping.targets(torch.full((1, 3), 1.5), q), torch.tensor([[1.125, 0.5, 0.375]]))
    torch.testing.assert_close(mapping.targets(torch.full((1, 3), -0.4), q), torch.tensor([[-0.3, -0.2, -0.3]]))
    # the inverse: offset 2.0 lies beyond c s = 1.5 (a = c = 2); 0.2 / 0.5 = 0.4; 0.3 inside c s = 0.375: 0.3 / 0.75
    a = mapping.actions_for(torch.tensor([[2.0, 0.2, 0.3]]), q)
    torch.testing.assert_close(a, torch.tensor([[2.0, 0.4, 0.4]]))


def test_held_arm_targets_its_default_pose_and_is_observed_as_zero():
    # joint 1 is the arm, held at q_0 = 0.3 whatever its action; the legs map as without hold_arm
    cfg = ActionsCfg(sigma=1.0, arm_scale=0.5, leg_scale=0.75, hold_arm=True)
    lower, upper = torch.full((3,), -1.0), torch.full((3,), 1.0)
    mapping = JointOffsetAction(cfg, torch.tensor([1]), lower, upper, default_pos=torch.tensor([0.0, 0.3, 0.0]))
    q = torch.tensor([[0.1, -0.4, 0.0]])
    a = torch.tensor([[0.5, 0.8, -1.0]])
    torch.testing.assert_close(mapping.targets(a, q), torch.tensor([[0.1 + 0.375, 0.3, -0.75]]))
    torch.testing.assert_close(mapping.observed(a), torch.tensor([[0.5, 0.0, -1.0]]))
    torch.testing.assert_close(mapping.actions_for(torch.tensor([[0.4, 0.9, 0.0]]), q),
                               torch.tensor([[0.3 / 0.75, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="hold_arm"):
        JointOffsetAction(cfg, torch.tensor([1]), lower, upper)

def test_actions_relative_to_the_default_pose():
    # leg_reference default (joints 0, 2): q_target = clip(q_0 + s clamp(a / sigma, -1, 1), lo, hi) whatever q is
    # now; the arm (joint 1, arm_reference current) keeps q_t + s clamp(a / sigma, -1, 1)
    cfg = ActionsCfg(sigma=1.0, arm_scale=0.5, leg_scale=0.75, leg_reference="default")
    lower, upper = torch.full((3,), -1.0), torch.full((3,), 1.0)
    mapping = JointOffsetAction(cfg, torch.tensor([1]), lower, upper, default_pos=torch.tensor([0.2, -0.1, 0.6]))
    q = torch.tensor([[0.9, 0.4, -0.3], [-0.5, 0.0, 0.1]])
    a = torch.tensor([[0.0, 0.0, 0.0], [0.4, -2.0, 1.0]])  # row 2: 0.2 + 0.3, 0.0 - 0.5 (clamped), 0.6 + 0.75 -> 1
    torch.testing.assert_close(mapping.targets(a, q), torch.tensor([[0.2, 0.4, 0.6], [0.5, -0.5, 1.0]]))
    # the inverse: a = sigma clamp((q* - q_ref) / s, -1, 1)
    torch.testing.assert_close(mapping.actions_for(torch.tensor([[0.5, 0.15, 0.0], [0.2, -0.1, 0.6]]), q),
                               torch.tensor([[0.3 / 0.75, -0.25 / 0.5, -0.6 / 0.75], [0.0, -0.1 / 0.5, 0.0]]))
    # both groups from the default pose: the arm too
    both = JointOffsetAction(ActionsCfg(leg_reference="default", arm_reference="default"), torch.tensor([1]), lower,
                             upper, default_pos=torch.tensor([0.2, -0.1, 0.6]))
    torch.testing.assert_close(both.targets(torch.zeros(2, 3), q), torch.tensor([[0.2, -0.1, 0.6]] * 2))
    with pytest.raises(ValueError, match="default joint positions"):
        JointOffsetAction(cfg, torch.tensor([1]), lower, upper)


def test_one_arm_scale_per_arm_joint():
    # joints 1 and 3 are the arm with scales 3.0 and 0.5, from the default pose (0.5, -1.0); joints 0, 2 legs
    # (current, 0.75): q_target = clip(q_ref + s_j clamp(a / sigma, -1, 1), lo, hi)
    cfg = ActionsCfg(sigma=1.0, arm_scale=(3.0, 0.5), leg_scale=0.75, arm_reference="default")
    lower, upper = torch.full((4,), -3.0), torch.full((4,), 3.0)
    arm = torch.tensor([1, 3])
    mapping = JointOffsetAction(cfg, arm, lower, upper, default_pos=torch.tensor([0.0, 0.5, 0.0, -1.0]))
    q = torch.tensor([[0.1, 2.0, -0.2, 0.0]])
    a = torch.tensor([[0.4, 0.5, -0.4, -2.0]])  # joint 1: 0.5 + 3.0 * 0.5 = 2.0; joint 3: -1.0 - 0.5 (clamped)
    torch.testing.assert_close(mapping.targets(a, q), torch.tensor([[0.1 + 0.3, 2.0, -0.2 - 0.3, -1.5]]))
    a = torch.tensor([[0.0, 1.0, 0.0, 1.0]])  # joint 1: 0.5 + 3.0 = 3.5, clipped to the limit 3.0
    torch.testing.assert_close(mapping.targets(a, q), torch.tensor([[0.1, 3.0, -0.2, -0.5]]))
    torch.testing.assert_close(mapping.actions_for(torch.tensor([[0.1, -0.4, -0.2, -0.8]]), q),
                               torch.tensor([[0.0, -0.9 / 3.0, 0.0, 0.2 / 0.5]]))
    with pytest.raises(ValueError, match="3 values for 2 arm joints"):
        JointOffsetAction(ActionsCfg(arm_scale=(1.0, 1.0, 1.0)), arm, lower, upper)


def test_contact_and_air_time_timers_over_time():
    # one env, two feet; foot 0: contact, air, air, contact, contact; foot 1 always in contact
    buffers = MdpBuffers(1, 1, 2, 4, contact_force=1.0, device=torch.device("cpu"))
    robot = lambda fz: NS(foot_force_w=torch.tensor([[[0, 0, fz[0]], [0, 0, fz[1]]]], dtype=torch.float32),  # noqa: E731
                          joint_pos=torch.zeros(1, 1), ee_pos_t=torch.zeros(1, 3), ee_quat_t=torch.tensor([[1.0, 0, 0, 0]]))
    buffers.reset(torch.tensor([0]), robot((10.0, 10.0)))
    seen = []
    for fz in [(10.0, 10.0), (0.5, 10.0), (0.0, 10.0), (20.0, 10.0), (20.0, 10.0)]:  # 0.5 N is below 1 N: air
        buffers.update(robot(fz), DT)
        b = buffers
        seen.append((b.contact[0].tolist(), b.first_contact[0].tolist(), round(b.air_time[0, 0].item(), 6),
                     round(b.contact_time[0, 0].item(), 6), round(b.last_air_time[0, 0].item(), 6),
                     round(b.last_contact_time[0, 0].item(), 6), round(b.contact_time[0, 1].item(), 6)))
    assert seen == [
        ([True, True], [False, False], 0.0, 0.02, 0.0, 0.0, 0.02),
        ([False, True], [False, False], 0.02, 0.0, 0.0, 0.02, 0.04),  # lift-off: last contact time 0.02 s
        ([False, True], [False, False], 0.04, 0.0, 0.0, 0.02, 0.06),
        ([True, True], [True, False], 0.0, 0.02, 0.04, 0.02, 0.08),  # touch-down after 0.04 s in the air
        ([True, True], [False, False], 0.0, 0.04, 0.04, 0.02, 0.1),
    ]


def test_waypoint_buffers_give_the_path_step_from_the_episode_start():
    """At reset the path starts at the EE (0.5, 0, 0.3); each step's begin_step shifts the waypoints: the
    first step's path step is waypoint - EE, the next ones waypoint to waypoint."""
    buffers = MdpBuffers(1, 1, 4, 2, contact_force=1.0, device=torch.device("cpu"))
    ee = torch.tensor([[0.5, 0.0, 0.3]])
    robot = NS(foot_force_w=torch.zeros(1, 4, 3), joint_pos=torch.zeros(1, 1), ee_pos_t=ee,
               ee_quat_t=torch.tensor([[1.0, 0, 0, 0]]))
    buffers.reset(torch.tensor([0]), robot)
    steps = []
    for wp in ([0.51, 0.0, 0.3], [0.52, 0.01, 0.3]):
        buffers.begin_step(torch.zeros(1, 1), robot, torch.tensor([wp]))
        steps.append((buffers.waypoint_pos_t - buffers.prev_waypoint_pos_t)[0].tolist())
    torch.testing.assert_close(torch.tensor(steps), torch.tensor([[0.01, 0.0, 0.0], [0.01, 0.01, 0.0]]))
