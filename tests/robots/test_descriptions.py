"""Every registered robot description agrees with its MJCF (names, orders, limits, gains, masses) and its
measured heights: what envs/ and deploy/ read from a description is what MuJoCo simulates."""

import mujoco
import numpy as np
import pytest

import robots

OBJ = mujoco.mjtObj


@pytest.fixture(scope="module", params=sorted(robots.ROBOTS))
def robot(request):
    desc = robots.ROBOTS[request.param]
    return desc, mujoco.MjModel.from_xml_path(desc.xml_path)


def test_actuators_joints_and_groups_follow_the_description(robot):
    r, m = robot
    actuated = [mujoco.mj_id2name(m, OBJ.mjOBJ_JOINT, j) for j in m.actuator_trnid[:, 0]]
    assert tuple(actuated) == r.joint_names and m.nu == r.num_joints
    assert set(r.arm_joints) | set(r.leg_joints) == set(r.joint_names) and not set(r.arm_joints) & set(r.leg_joints)
    assert [m.joint(j).qposadr[0] for j in r.joint_names] == list(range(7, 7 + r.num_joints))
    np.testing.assert_allclose(m.jnt_range[[m.joint(j).id for j in r.joint_names]], r.joint_limits)
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], r.kp)
    np.testing.assert_allclose(-m.actuator_biasprm[:, 2], r.kd)
    np.testing.assert_allclose(m.actuator_forcerange[:, 1], r.torque_limits)
    assert sum(m.body_mass) == pytest.approx(r.total_mass, abs=1e-6)


def test_every_named_element_exists_with_one_entry_per_foot(robot):
    r, m = robot
    for name in (r.base_body, r.arm_base_body, r.ee_payload_body, *r.robot_contact_bodies, *r.arm_contact_bodies):
        assert mujoco.mj_name2id(m, OBJ.mjOBJ_BODY, name) >= 0, name
    for name in (r.ee_site, r.shoulder_site, r.imu_site, *r.foot_sites):
        assert mujoco.mj_name2id(m, OBJ.mjOBJ_SITE, name) >= 0, name
    for name in (*r.foot_contact_sensors, *r.robot_contact_sensors, *r.arm_contact_sensors, *r.foot_vel_sensors,
                 r.ee_linvel_sensor, r.ee_angvel_sensor):
        assert mujoco.mj_name2id(m, OBJ.mjOBJ_SENSOR, name) >= 0, name
    f = len(r.feet)
    assert len(r.foot_sites) == len(r.foot_geoms) == len(r.foot_contact_sensors) == len(r.foot_vel_sensors) == f
    assert r.base_body in r.robot_contact_bodies


def _default_data(r, m, height):
    d = mujoco.MjData(m)
    d.qpos[:7] = [0, 0, height, 1, 0, 0, 0]
    d.qpos[7:] = d.ctrl[:] = r.default_joint_pos
    mujoco.mj_forward(m, d)
    return d


def test_spawn_and_nominal_heights_are_measured_ones_and_the_ee_starts_in_front_above_the_shoulder(robot):
    r, m = robot
    d = _default_data(r, m, r.spawn_base_height)
    soles = [d.geom_xpos[m.geom(g).id][2] - m.geom_size[m.geom(g).id][0] for g in r.foot_geoms]
    assert min(soles) == pytest.approx(0.0, abs=2e-3)  # the rigid default pose touches the ground
    ee, shoulder = d.site_xpos[m.site(r.ee_site).id], d.site_xpos[m.site(r.shoulder_site).id]
    assert ee[0] > shoulder[0] + 0.1 and ee[2] > shoulder[2] + 0.1
    # as tests/robots/test_model.py: 2 s to settle under PD at the default targets, then 5 s standing still
    for _ in range(800):
        mujoco.mj_step(m, d)
    feet0 = np.array([d.site_xpos[m.site(s).id][:2] for s in r.foot_sites])
    h0 = d.qpos[2]
    for _ in range(2000):
        mujoco.mj_step(m, d)
    slip = np.linalg.norm(np.array([d.site_xpos[m.site(s).id][:2] for s in r.foot_sites]) - feet0, axis=1).max()
    assert abs(d.qpos[2] - h0) < 5e-3 and slip < 5e-3
    assert d.qpos[2] == pytest.approx(r.nominal_base_height, abs=5e-3)


def test_stands_at_the_cpu_candidate_physics(robot):
    """The stance check at the candidate CPU physics (200 Hz, PGS 10 iterations: benchmarks/
    train_throughput.py CPU_SETTINGS): 2 s to settle, 5 s standing, torso drift and foot slip < 5 mm, settled
    height within 5 mm of the one measured at the MJCF's 400 Hz Newton, no MuJoCo warning."""
    from robots.spec import apply_physics

    r = robot[0]
    m = mujoco.MjModel.from_xml_path(r.xml_path)  # a copy of its own: the fixture's model stays the MJCF's
    apply_physics(m, timestep=0.005, solver="pgs", iterations=10)
    d = _default_data(r, m, r.spawn_base_height)
    per_s = round(1.0 / m.opt.timestep)
    for _ in range(2 * per_s):
        mujoco.mj_step(m, d)
    feet0, h0, heights = np.array([d.site_xpos[m.site(s).id][:2] for s in r.foot_sites]), d.qpos[2], []
    for _ in range(5 * per_s):
        mujoco.mj_step(m, d)
        heights.append(d.qpos[2])
    slip = np.linalg.norm(np.array([d.site_xpos[m.site(s).id][:2] for s in r.foot_sites]) - feet0, axis=1).max()
    assert np.abs(np.array(heights) - h0).max() < 5e-3 and slip < 5e-3
    assert h0 == pytest.approx(r.nominal_base_height, abs=5e-3)
    assert sum(w.number for w in d.warning) == 0


def _arm_step_response(r, **physics) -> np.ndarray:
    """Arm joint positions at 20, 60, 100 and 300 ms after a 0.2 rad step of every arm joint's PD target (torso
    welded 1 m up, from the default pose at rest), relative to the step."""
    from robots.spec import apply_physics, robot_spec

    m = robot_spec(r, True, 1.0, 0.0).compile()
    apply_physics(m, **physics)
    d = mujoco.MjData(m)
    arm = [m.joint(j).qposadr[0] for j in r.arm_joints]
    d.qpos[[m.joint(j).qposadr[0] for j in r.joint_names]] = d.ctrl[:] = r.default_joint_pos
    mujoco.mj_forward(m, d)
    d.ctrl[list(r.joint_indices("arm"))] += 0.2
    out = []
    for t in (0.02, 0.06, 0.1, 0.3):
        while d.time < t - 1e-9:
            mujoco.mj_step(m, d)
        out.append((d.qpos[arm] - np.array(r.default_joint_pos)[list(r.joint_indices("arm"))]) / 0.2)
    return np.array(out)


def test_the_arm_pd_response_is_the_same_at_the_cpu_candidate_physics(robot):
    """The arm's position servos (the light wrist included) respond to a step of their targets at
    200 Hz PGS 10 and 250 Hz as at the MJCF's 400 Hz Newton -- within 2 % of the step at 20-300 ms (measured:
    within 1 %) -- so a coarser physics step does not change how the arm follows the policy's targets."""
    reference = _arm_step_response(robot[0])
    # every joint has moved by most of the step at 300 ms (measured: 0.97-1.68 of it; the arm carries its weight
    # here, so the elbow flexion settles 0.09 rad past its target and the shoulder flexion swings past it first):
    # none is stuck, so the comparison below compares moving servos
    assert (reference[-1] > 0.8).all(), reference[-1]
    for physics in ({"timestep": 0.005, "solver": "pgs", "iterations": 10}, {"timestep": 0.004}):
        np.testing.assert_allclose(_arm_step_response(robot[0], **physics), reference, atol=0.02)


def test_joint_selections_by_name(robot):
    r, _ = robot
    assert [r.joint_names[i] for i in r.joint_indices("arm")] == list(r.arm_joints)
    assert [r.joint_names[i] for i in r.joint_indices("legs")] == list(r.leg_joints)
    assert [r.joint_names[i] for i in r.joint_indices([".*_HAA"])] == [f"{f}_HAA" for f in r.feet]
    with pytest.raises(ValueError, match="closest: \\['LF_HAA'"):
        r.joint_indices("LF_HA")


def test_joint_values_by_selection(robot):
    """{".*_HFE": 1.5, "arm": 2}: the arm's joints 2, each HFE 1.5, the rest the default 1; a joint named twice
    is an error."""
    r, _ = robot
    values = r.joint_values({".*_HFE": 1.5, "arm": 2.0}, 1.0)
    expected = [2.0 if n in r.arm_joints else 1.5 if n.endswith("_HFE") else 1.0 for n in r.joint_names]
    assert values == expected and values.count(1.5) == len(r.feet)
    assert r.joint_values({}, 1.0) == [1.0] * r.num_joints
    with pytest.raises(ValueError, match="named by two selections"):
        r.joint_values({"legs": 1.5, "LF_HFE": 2.0}, 1.0)
