"""The decoupled baseline's arm IK (deploy.baselines.arm_ik) on Pinocchio: its kinematics agree with MuJoCo's,
it reaches reachable poses, saturates on unreachable ones, and a pure twist gives the DLS joint velocity."""

import mujoco
import numpy as np
import pinocchio as pin

import robots
from batch_check import assert_batch_equals_alone
from deploy.baselines.arm_ik import ArmIk, ArmIkCfg
from deploy.baselines.kinematics import Kinematics

R = robots.ANYMAL_D_ARM
KIN = Kinematics(R)
ARM = np.array(R.joint_indices("arm"))
BASE_POS, BASE_QUAT = np.array([0.3, -0.2, 0.55]), np.array([np.cos(0.35), 0.0, 0.0, np.sin(0.35)])  # 40 deg yaw


def state(joints, base_pos=BASE_POS, base_quat=BASE_QUAT):
    return KIN.configuration(base_pos, base_quat, joints), np.zeros(KIN.model.nv)


def ee_pose(q):
    KIN.update(q)
    return KIN.pose(KIN.ee)


def random_arm(rng, spread=None, margin=0.3):
    """Arm joints uniform within the limits (less a margin), or within +-spread of the default pose."""
    lo, hi = KIN.lower[ARM] + margin, KIN.upper[ARM] - margin
    joints = np.array(R.default_joint_pos)
    if spread is not None:
        lo, hi = np.maximum(lo, joints[ARM] - spread), np.minimum(hi, joints[ARM] + spread)
    joints[ARM] = rng.uniform(np.maximum(lo, -2.5), np.minimum(hi, 2.5))
    return joints


def track(ik, joints, pos_des, rot_des, steps):
    """Kinematic closed loop: the drives reach the targets every step (the base does not move)."""
    joints = joints.copy()
    ik.reset(state(joints)[0])
    for _ in range(steps):
        q, v = state(joints)
        joints[ARM] = ik.step(q, v, pos_des, rot_des)
    return joints


def test_pinocchio_frames_are_mujocos_site_poses():
    model = mujoco.MjModel.from_xml_path(R.xml_path)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    for _ in range(10):
        joints = random_arm(rng)
        data.qpos[:3], data.qpos[3:7], data.qpos[7:] = BASE_POS, BASE_QUAT, joints
        mujoco.mj_kinematics(model, data)
        pos, rot = ee_pose(state(joints)[0])
        np.testing.assert_allclose(pos, data.site(R.ee_site).xpos, atol=1e-9)
        np.testing.assert_allclose(rot, data.site(R.ee_site).xmat.reshape(3, 3), atol=1e-9)


def test_reaches_reachable_poses_within_1_mm_and_1_deg():
    rng = np.random.default_rng(1)
    ik = ArmIk(KIN, dt=0.02)
    start = np.array(R.default_joint_pos)
    for _ in range(8):
        goal_pos, goal_rot = ee_pose(state(random_arm(rng, spread=0.6))[0])  # a pose the arm takes near here
        final = track(ik, start, goal_pos, goal_rot, steps=1000)  # 20 s: slow only near singular goals
        pos, rot = ee_pose(state(final)[0])
        assert np.linalg.norm(pos - goal_pos) < 1e-3
        assert np.degrees(np.linalg.norm(pin.log3(goal_rot @ rot.T))) < 1.0
        assert np.all(final[ARM] >= KIN.lower[ARM] - 1e-12) and np.all(final[ARM] <= KIN.upper[ARM] + 1e-12)


def test_unreachable_goal_saturates_within_the_limits_and_does_not_diverge():
    ik = ArmIk(KIN, dt=0.02)
    start = np.array(R.default_joint_pos)
    pos0, rot0 = ee_pose(state(start)[0])
    goal = pos0 + np.array([3.0, 0.0, 1.0])  # 3 m beyond the shoulder: out of reach
    distances, joints, speeds = [], start.copy(), []
    ik.reset(state(joints)[0])
    for _ in range(600):
        q, v = state(joints)
        previous = joints[ARM].copy()
        joints[ARM] = ik.step(q, v, goal, rot0)
        speeds.append(np.abs(joints[ARM] - previous).max() / 0.02)
        distances.append(np.linalg.norm(ee_pose(state(joints)[0])[0] - goal))
    assert np.all(np.isfinite(joints))
    assert np.all(joints[ARM] >= KIN.lower[ARM] - 1e-12) and np.all(joints[ARM] <= KIN.upper[ARM] + 1e-12)
    assert max(speeds) <= max(np.array(R.velocity_limits)[ARM]) + 1e-9  # bounded speeds through singular poses
    assert distances[-1] < distances[0] - 0.3  # it stretched towards the goal ...
    assert abs(distances[-1] - distances[-100]) < 1e-3 and speeds[-1] < 1e-2  # ... and stopped there


def test_near_a_singular_pose_the_damping_bounds_the_joint_speed():
    """At the arm's singular wrist (q5 = 0, smallest singular value ~0) a twist along the lost direction asks
    for an unbounded speed without damping; the variable damping keeps it below |nu| / (2 lambda)."""
    joints = np.array(R.default_joint_pos)
    joints[ARM[4]] = 0.0
    q, v = state(joints)
    pos, rot = ee_pose(q)
    KIN.update(q)
    u, s, _ = np.linalg.svd(KIN.jacobian(KIN.ee)[:, KIN.v_idx[ARM]])
    assert s[-1] < 1e-3
    nu = 0.1 * u[:, -1]  # 0.1 m/s (or rad/s) along the direction the arm cannot move in
    qd = ArmIk(KIN, dt=0.02).joint_velocity(q, v, pos, rot, nu[:3], nu[3:])
    # sigma / (sigma^2 + lambda^2) <= 1 / (2 lambda), lambda ~ 0.05: at most 1 rad/s per 0.1 of twist
    assert np.all(np.isfinite(qd)) and np.linalg.norm(qd) < 0.1 / (2 * 0.05 * 0.99)


def test_pure_twist_gives_the_damped_least_squares_joint_velocity():
    """No pose error, base at rest: qd = sum_i sigma_i / (sigma_i^2 + lambda^2) (u_i . nu) v_i over the SVD of
    the arm Jacobian, with lambda^2 = (1 - (sigma_min / threshold)^2) damping^2 below the threshold; undamped,
    J qd = nu, checked against finite differences of the forward kinematics."""
    rng = np.random.default_rng(2)
    joints = random_arm(rng, spread=0.6)
    q, v = state(joints)
    pos, rot = ee_pose(q)
    nu = np.array([0.05, -0.02, 0.03, 0.1, 0.2, -0.1])
    KIN.update(q)
    u, s, vt = np.linalg.svd(KIN.jacobian(KIN.ee)[:, KIN.v_idx[ARM]])
    for damping, threshold in ((0.05, 2 * s.min()), (0.05, 0.5 * s.min())):  # damped, then not
        ik = ArmIk(KIN, dt=0.02, cfg=ArmIkCfg(damping=damping, damping_threshold=threshold))
        qd = ik.joint_velocity(q, v, pos, rot, nu[:3], nu[3:])
        lam2 = max(0.0, 1 - (s.min() / threshold) ** 2) * damping ** 2  # 0.75 damping^2, then 0
        expected = sum(s[i] / (s[i] ** 2 + lam2) * (u[:, i] @ nu) * vt[i] for i in range(6))
        np.testing.assert_allclose(qd, expected, atol=1e-10)
    eps = 1e-6
    moved = joints.copy()
    moved[ARM] += qd * eps
    pos1, rot1 = ee_pose(state(moved)[0])
    np.testing.assert_allclose((pos1 - pos) / eps, nu[:3], atol=1e-4)
    np.testing.assert_allclose(pin.log3(rot1 @ rot.T) / eps, nu[3:], atol=1e-4)


def test_torso_motion_is_compensated():
    """A torso twist alone (zero desired twist, zero pose error): the arm moves against it, so the EE's world
    velocity J_base v_base + J_arm qd is ~0 (to the damping's residual)."""
    joints = random_arm(np.random.default_rng(3), spread=0.6)
    q, v = state(joints)
    v[:6] = [0.2, 0.1, 0.0, 0.0, 0.0, 0.3]  # body-frame torso twist
    pos, rot = ee_pose(q)
    undamped = ArmIkCfg(damping_threshold=0.0)
    qd = ArmIk(KIN, dt=0.02, cfg=undamped).joint_velocity(q, v, pos, rot, np.zeros(3), np.zeros(3))
    KIN.update(q)
    jac = KIN.jacobian(KIN.ee)
    np.testing.assert_allclose(jac[:, :6] @ v[:6] + jac[:, KIN.v_idx[ARM]] @ qd, 0.0, atol=1e-8)


def test_a_batch_gives_each_robot_its_own_targets():
    """Robots stepped together (one restarted midway, some at a joint limit) get exactly what each gets alone."""
    rng = np.random.default_rng(5)
    n = 5
    joints = np.stack([random_arm(rng, margin=0.0) for _ in range(n)])
    joints[::2, ARM[1]] = KIN.lower[ARM[1]]
    q = KIN.configuration(np.tile(BASE_POS, (n, 1)), np.tile(BASE_QUAT, (n, 1)), joints)
    v = rng.normal(size=(n, KIN.model.nv))
    pos, rot = rng.uniform(-1, 1, (n, 3)), np.stack([pin.exp3(w) for w in rng.normal(size=(n, 3))])
    lin, ang = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    assert_batch_equals_alone(ArmIk(KIN, 0.02, num=n), [ArmIk(KIN, 0.02) for _ in range(n)], q, v, pos, rot, lin, ang,
                              KIN.q_idx[ARM], restart=1)
