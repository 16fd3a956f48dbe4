"""The whole-body IK baseline (deploy.baselines.wbik): the feet stay within 5 mm while the EE moves, the EE
reaches its goal, joint limits hold, every step gives finite targets for random states, and the static
feed-forward carries the robot's weight (MuJoCo's masses) on the feet."""

import numpy as np
import pinocchio as pin

import robots
from batch_check import assert_batch_equals_alone
from deploy.baselines.arm_ik import ArmIk
from deploy.baselines.kinematics import Kinematics
from deploy.baselines.wbik import WholeBodyIk

R = robots.ANYMAL_D_ARM
KIN = Kinematics(R)
DT = 0.02


def standing_q(yaw=0.6):
    return KIN.configuration([0.2, 0.1, R.nominal_base_height], [np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)],
                             R.default_joint_pos)


def kinematic_run(ik, q, goal_pos, goal_rot, steps):
    """The drives reach the commanded joints every step (the targets' static feed-forward is what a loaded PD
    drive lags by) and the torso moves as the IK's velocity says (no dynamics). One robot, or a batch (q (N, nq),
    goal_pos (N, 3)): (final q, the worst foot displacement of each)."""
    q = np.atleast_2d(q).copy()
    ik.reset(q)
    feet0 = [_feet(x) for x in q]
    worst = np.zeros(len(q))
    for _ in range(steps):
        ik.step(q, None, goal_pos, goal_rot)
        for i in range(len(q)):
            q[i] = pin.integrate(KIN.model, q[i], ik.nu[i] * DT)
            q[i, KIN.q_idx] = ik.q_cmd[i]
            worst[i] = max(worst[i], np.abs(_feet(q[i]) - feet0[i]).max())
    return (q[0], worst[0]) if len(q) == 1 else (q, worst)


def _feet(q):
    KIN.update(q)
    return np.array([KIN.pose(f)[0] for f in KIN.feet])


def test_feet_stay_within_5_mm_while_the_ee_moves_to_its_goal():
    q = standing_q()
    KIN.update(q)
    pos0, rot0 = KIN.pose(KIN.ee)
    offsets = np.array([[0.15, 0.0, -0.2], [0.0, 0.2, 0.1], [-0.1, -0.15, -0.3]])
    goals = pos0 + offsets  # three robots, one batch
    finals, worst = kinematic_run(WholeBodyIk(KIN, DT, num=3), np.stack([q] * 3), goals, rot0, steps=300)
    for final, goal, offset, feet in zip(finals, goals, offsets, worst):
        KIN.update(final)
        pos, rot = KIN.pose(KIN.ee)
        assert feet < 5e-3, offset
        assert np.linalg.norm(pos - goal) < 2e-3 and np.degrees(np.linalg.norm(pin.log3(rot0 @ rot.T))) < 1.0, offset
        joints = KIN.joint_positions(final)
        assert np.all(joints >= KIN.lower - 1e-9) and np.all(joints <= KIN.upper + 1e-9)


def test_the_torso_helps_reach_beyond_the_arm():
    """A goal 0.25 m lower than the arm alone reaches from the torso's pose: the whole body gets closer than the
    arm IK (torso fixed), with the feet still held."""
    q = standing_q()
    KIN.update(q)
    pos0, rot0 = KIN.pose(KIN.ee)
    goal = pos0 + np.array([0.35, 0.0, -0.9])  # far down in front: needs the torso to lean or crouch
    final, worst = kinematic_run(WholeBodyIk(KIN, DT), q, goal, rot0, steps=400)
    KIN.update(final)
    whole = np.linalg.norm(KIN.pose(KIN.ee)[0] - goal)
    arm_ik, joints = ArmIk(KIN, DT), q.copy()
    arm = np.array(R.joint_indices("arm"))
    arm_ik.reset(q)
    for _ in range(400):
        targets = arm_ik.step(joints, np.zeros(KIN.model.nv), goal, rot0)
        joints[KIN.q_idx[arm]] = targets
    KIN.update(joints)
    arm_only = np.linalg.norm(KIN.pose(KIN.ee)[0] - goal)
    assert worst < 5e-3 and whole < arm_only - 0.05


def test_random_states_give_finite_targets_within_the_limits():
    rng = np.random.default_rng(0)
    for _ in range(20):
        joints = np.array(R.default_joint_pos) + rng.uniform(-0.3, 0.3, R.num_joints)
        joints = np.clip(joints, KIN.lower, KIN.upper)
        quat = rng.normal(size=4)
        q = KIN.configuration(rng.uniform(-1, 1, 3), quat / np.linalg.norm(quat), joints)
        ik = WholeBodyIk(KIN, DT)
        goal = rng.uniform(-1, 1, 3)
        targets = ik.step(q, None, goal, np.eye(3), rng.normal(size=3), rng.normal(size=3))
        assert targets.shape == (R.num_joints,) and np.all(np.isfinite(targets))
        assert np.all(targets >= KIN.lower - 1e-9) and np.all(targets <= KIN.upper + 1e-9)
        lead = np.where(ik.legs, ik.cfg.max_leg_lead, ik.cfg.max_lead)
        assert np.all(np.abs(ik.q_cmd[0] - joints) <= lead + 1e-9)
        KIN.update(q)  # the targets are the commanded joints plus the static feed-forward, within the limits
        expected = np.clip(ik.q_cmd[0] + KIN.static_torques(q, KIN.feet) / np.array(R.kp), KIN.lower, KIN.upper)
        np.testing.assert_allclose(targets, expected, atol=1e-9)


def random_states(rng, n):
    joints = np.clip(np.array(R.default_joint_pos) + rng.uniform(-0.5, 0.5, (n, R.num_joints)), KIN.lower, KIN.upper)
    joints[::3, R.joint_indices("arm")[1]] = KIN.lower[R.joint_indices("arm")[1]]  # some at a limit
    quat = rng.normal(size=(n, 4))
    q = KIN.configuration(rng.uniform(-1, 1, (n, 3)), quat / np.linalg.norm(quat, axis=1, keepdims=True), joints)
    rots = np.stack([pin.exp3(w) for w in rng.normal(size=(n, 3))])
    return q, rng.uniform(-1, 1, (n, 3)), rots, rng.normal(size=(n, 3)), rng.normal(size=(n, 3))


def test_a_batch_gives_each_robot_its_own_targets():
    """Robots stepped together (one of them restarted midway) get exactly the targets each gets alone."""
    rng = np.random.default_rng(4)
    q, pos, rot, lin, ang = random_states(rng, 6)
    assert_batch_equals_alone(WholeBodyIk(KIN, DT, num=6), [WholeBodyIk(KIN, DT) for _ in range(6)], q, None, pos, rot,
                              lin, ang, KIN.q_idx, restart=4)


def test_static_feet_forces_carry_the_weight():
    """The least-norm foot forces of the static feed-forward carry the robot's weight: the sum of MuJoCo's
    body masses x g (605 N), or without the arm's (505 N, tests/robots/test_model.py) when the simulator
    compensates it; no net horizontal force, and an arm with no weight to carry needs no torque."""
    import mujoco

    model = mujoco.MjModel.from_xml_path(R.xml_path)
    arm_bodies = [b for b in range(model.nbody) if _in_arm(model, b)]
    total = float(model.body_mass.sum()) * 9.81
    arm = float(model.body_mass[arm_bodies].sum()) * 9.81
    q = standing_q()
    for fraction, weight in ((0.0, total), (1.0, total - arm)):
        kin = Kinematics(R, fraction)
        kin.update(q)
        forces = kin.static_forces(q, kin.feet)
        np.testing.assert_allclose(forces.sum(axis=0), [0.0, 0.0, weight], atol=1e-6 * weight)
    tau = kin.static_torques(q, kin.feet)
    np.testing.assert_allclose(tau[R.joint_indices("arm")], 0.0, atol=1e-9)


def _in_arm(model, body: int) -> bool:
    """Whether ``body`` is in the subtree of the arm's base body (the bodies the env gravity-compensates)."""
    import mujoco

    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, R.arm_base_body)
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False


def test_the_balance_task_keeps_the_centre_of_mass_over_the_feet():
    """A goal far out to the side and down: without the balance task the torso leans until the centre of mass
    is well off the feet's centroid; with it the CoM ends within com_margin (+1 mm) of it, feet still held."""
    from deploy.baselines.wbik import WbikCfg

    q = standing_q(yaw=0.0)
    KIN.update(q)
    pos0, rot0 = KIN.pose(KIN.ee)
    goal = pos0 + np.array([-0.2, 0.7, -0.6])
    offsets = {}
    for gain in (None, 2.0):
        final, worst = kinematic_run(WholeBodyIk(KIN, DT, WbikCfg(com_gain=gain)), q, goal, rot0, steps=400)
        com, _ = KIN.weight_com(final)
        centroid = np.mean(_feet(final), axis=0)
        offsets[gain] = np.linalg.norm((com - centroid)[:2])
        assert worst < 5e-3
    assert offsets[2.0] <= WbikCfg().com_margin + 1e-3 < offsets[None]
