"""The pieces of the env step that were only exercised end to end, each against hand-worked numbers on
constructed inputs: the action mapping, the contact and air-time timers over time, the terminations, the
pushes (size, interval, the world-to-body mapping of their angular part) and which body each wrench goes to."""

import math
from types import SimpleNamespace as NS

import pytest
import torch

from envs import lie
from envs.env_cfg import ActionsCfg, RandomizationCfg, TerminationsCfg
from envs.mdp.actions import JointOffsetAction
from envs.mdp.buffers import MdpBuffers
from envs.mdp.randomization import Randomizer
from envs.mdp.terminations import terminated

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


def _robot(roll=0.0, pitch=0.0, height=0.5, torso_force=0.0):
    quat = lie.quat_from_euler_xyz(torch.tensor([roll]), torch.tensor([pitch]), torch.tensor([0.3]))
    return NS(base_pos_w=torch.zeros(1, 3), base_quat_w=quat, base_height=torch.tensor([height]),
              torso_contact_force=torch.tensor([torso_force]))


@pytest.mark.parametrize("robot,done", [
    (_robot(), False), (_robot(roll=0.99), False), (_robot(roll=-1.01), True), (_robot(pitch=1.01), True),
    (_robot(torso_force=0.9), False), (_robot(torso_force=1.1), True), (_robot(height=0.24), True)])
def test_terminations_tilt_torso_contact_and_height(robot, done):
    cfg = TerminationsCfg(max_roll_pitch=1.0, contact_force=1.0, min_base_height=0.25)
    assert terminated(cfg, robot, True, 0.25).item() is done
    assert not terminated(cfg, robot, False, 0.25).item()  # a welded torso never falls


def test_torso_contact_termination_can_be_switched_off():
    cfg = TerminationsCfg(torso_contact=False, contact_force=1.0)
    assert not terminated(cfg, _robot(torso_force=50.0), True, 0.25).item()


class FakeBackend:
    """Records what the randomizer asks of a physics backend (2 envs, nv = 7)."""

    def __init__(self):
        self.num_envs, self.device = 2, torch.device("cpu")
        self.model = NS(geom_friction=torch.full((10, 3), 0.8).numpy(), body_mass=torch.full((5,), 3.0).numpy(), nv=7)
        self.wrenches, self.qvel_changes = [], []

    def set_external_wrench(self, bodies, wrench):
        self.wrenches.append((bodies.tolist(), wrench.clone()))

    def add_qvel(self, ids, delta):
        self.qvel_changes.append((ids.tolist(), delta.clone()))

    def set_geom_friction(self, ids, geoms, mu):
        pass

    def set_body_mass(self, ids, body, mass):
        pass


def test_pushes_come_every_interval_with_the_angular_part_in_the_body_frame():
    cfg = RandomizationCfg(push_interval_range=(0.1, 0.1), push_lin_vel=0.3, push_ang_vel=0.4,
                           wrench_off_range=(100.0, 100.0))
    backend = FakeBackend()
    r = Randomizer(cfg, backend, torch.tensor([0, 1]), base_body=1, ee_body=4, floating_base=True, dt=DT,
                   gen=torch.Generator().manual_seed(0))
    r.reset(torch.arange(2))
    yaw90 = lie.quat_from_euler_xyz(torch.zeros(2), torch.zeros(2), torch.full((2,), math.pi / 2))
    steps = []
    for k in range(12):
        r.step(yaw90)
        if backend.qvel_changes and len(backend.qvel_changes) > len(steps):
            steps.append(k)
    assert steps == [4, 9]  # every 0.1 s = 5 control steps (the first after 5 steps: k = 4)
    ids, delta = backend.qvel_changes[-1]
    push = r.push  # world frame (dv, dw) of the last push
    assert ids == [0, 1] and (push[:, :3].abs() <= 0.3).all() and (push[:, 3:].abs() <= 0.4).all()
    torch.testing.assert_close(delta[:, :3], push[:, :3])  # the free joint's linear velocity is in the world frame
    # its angular velocity is in the body frame: with the torso turned 90 deg about z, w_B = (w_y, -w_x, w_z)
    torch.testing.assert_close(delta[:, 3:6], torch.stack((push[:, 4], -push[:, 3], push[:, 5]), -1), atol=1e-6, rtol=0)
    assert (delta[:, 6:] == 0).all()


def test_push_speed_is_exact_and_horizontal():
    cfg = RandomizationCfg(push_lin_speed=0.5, push_interval_range=(0.02, 0.02), wrench_off_range=(100.0, 100.0))
    backend = FakeBackend()
    r = Randomizer(cfg, backend, torch.tensor([0, 1]), 1, 4, True, DT, torch.Generator().manual_seed(1))
    r.reset(torch.arange(2))
    r.step(torch.tensor([[1.0, 0, 0, 0]] * 2))
    torch.testing.assert_close(r.push[:, :3].norm(dim=-1), torch.full((2,), 0.5))
    assert (r.push[:, 2] == 0).all()


def test_torso_wrench_goes_to_the_base_and_the_ee_force_to_the_ee_body():
    cfg = RandomizationCfg(wrench_off_range=(0.02, 0.02), wrench_on_range=(1.0, 1.0), torso_force=50.0,
                           torso_torque=20.0, ee_force=3.0, push_interval_range=(100.0, 100.0))
    backend = FakeBackend()
    r = Randomizer(cfg, backend, torch.tensor([0, 1]), base_body=1, ee_body=4, floating_base=True, dt=DT,
                   gen=torch.Generator().manual_seed(2))
    r.reset(torch.arange(2))
    r.step(torch.tensor([[1.0, 0, 0, 0]] * 2))  # the off time (one step) ends: both disturbances switch on
    bodies, wrench = backend.wrenches[-1]
    assert bodies == [1, 4]
    torch.testing.assert_close(wrench[:, 0], r.torso_wrench.value)
    assert (wrench[:, 0, :3].abs() <= 50).all() and (wrench[:, 0, 3:].abs() <= 20).all() and wrench[:, 0].abs().sum() > 0
    torch.testing.assert_close(wrench[:, 1, :3], r.ee_force.value)
    assert (wrench[:, 1, 3:] == 0).all() and (wrench[:, 1, :3].abs() <= 3).all() and wrench[:, 1].abs().sum() > 0


def test_ee_mass_zero_prob_gives_the_nominal_payload_that_often():
    from envs.mdp.randomization import sample_ee_mass
    n, gen = 40000, torch.Generator().manual_seed(3)
    mass = sample_ee_mass(n, RandomizationCfg(ee_mass=(0.5, 1.5), ee_mass_zero_prob=0.25), gen, "cpu")
    zero = mass == 0.0
    # Bernoulli(0.25) over 40000 draws: std sqrt(0.25 * 0.75 / 40000) = 0.0022; the rest U(0.5, 1.5), mean 1.0
    assert abs(zero.float().mean().item() - 0.25) < 0.01
    assert mass[~zero].min() >= 0.5 and mass[~zero].max() <= 1.5 and abs(mass[~zero].mean().item() - 1.0) < 0.01
    # the default draws U(ee_mass) only: no exact zero in a range that excludes it
    assert (sample_ee_mass(n, RandomizationCfg(ee_mass=(0.5, 1.5)), gen, "cpu") >= 0.5).all()
    assert (sample_ee_mass(8, RandomizationCfg(ee_mass_zero_prob=1.0), gen, "cpu") == 0).all()
    with pytest.raises(ValueError, match="ee_mass_zero_prob must be in"):
        RandomizationCfg(ee_mass_zero_prob=1.5)
