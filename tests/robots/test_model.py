"""The robot model: it loads, Pinocchio agrees on its kinematics, it stands, and it has the listed facts."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import robots
from robots import anymal_d_arm as C

R = robots.ANYMAL_D_ARM


@pytest.fixture(scope="module")
def model():
    return mujoco.MjModel.from_xml_path(R.xml_path)


def default_data(model, base_height=C.SPAWN_BASE_HEIGHT):
    data = mujoco.MjData(model)
    data.qpos[:7] = [0, 0, base_height, 1, 0, 0, 0]
    data.qpos[7:] = C.DEFAULT_JOINT_POS
    data.ctrl[:] = C.DEFAULT_JOINT_POS
    mujoco.mj_forward(model, data)
    return data


def test_loads_with_actuator_order_equal_to_qpos_order(model):
    assert (model.nq, model.nv, model.nu) == (25, 24, 18)
    actuated = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in model.actuator_trnid[:, 0]]
    assert tuple(actuated) == C.JOINT_NAMES
    qadr = [model.joint(name).qposadr[0] for name in C.JOINT_NAMES]
    assert qadr == list(range(7, 25))
    assert model.opt.timestep == 0.0025
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and model.opt.impratio == 100


def _pin_q(qpos):
    """MuJoCo free-joint quaternion (w, x, y, z) -> Pinocchio (x, y, z, w)."""
    return np.concatenate([qpos[:3], qpos[4:7], qpos[3:4], qpos[7:]])


def _pin_v(qpos, qvel):
    """MuJoCo free-joint linear velocity is world-frame, Pinocchio's is body-frame."""
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, qpos[3:7])
    return np.concatenate([rot.reshape(3, 3).T @ qvel[:3], qvel[3:]])


def test_pinocchio_agrees_on_ee_and_feet(model):
    pmodel = pin.buildModelFromMJCF(R.xml_path)
    pdata = pmodel.createData()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    lo, hi = np.clip(np.array(C.JOINT_LIMITS).T, -np.pi, np.pi)
    sites = (C.EE_SITE,) + C.FOOT_SITES
    max_err = 0.0
    for _ in range(100):
        quat = rng.normal(size=4)
        data.qpos[:] = np.concatenate([rng.uniform(-2, 2, 3), quat / np.linalg.norm(quat), rng.uniform(lo, hi)])
        data.qvel[:] = rng.normal(size=model.nv)
        mujoco.mj_forward(model, data)
        q, v = _pin_q(data.qpos), _pin_v(data.qpos, data.qvel)
        pin.forwardKinematics(pmodel, pdata, q, v)
        pin.updateFramePlacements(pmodel, pdata)
        for site in sites:
            fid = pmodel.getFrameId(site)
            placement = pdata.oMf[fid]
            vel = pin.getFrameVelocity(pmodel, pdata, fid, pin.LOCAL_WORLD_ALIGNED)
            mj_vel = np.zeros(6)  # (angular, linear), world-aligned at the site
            mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, model.site(site).id, mj_vel, 0)
            errs = [
                np.abs(placement.translation - data.site(site).xpos).max(),
                np.abs(placement.rotation - data.site(site).xmat.reshape(3, 3)).max(),
                np.abs(vel.linear - mj_vel[3:]).max(),
                np.abs(vel.angular - mj_vel[:3]).max(),
            ]
            max_err = max(max_err, *errs)
    print(f"max Pinocchio-MuJoCo error over 100 configurations: {max_err:.3e}")
    assert max_err < 1e-9


def test_stands_under_pd(model):
    """2 s to settle (kd = 2 leaves a ~2 Hz bounce that decays in ~2 s), then 5 s under PD at the default
    pose: base height drift and foot slip < 5 mm."""
    data = default_data(model)
    steps_per_s = round(1.0 / model.opt.timestep)
    for _ in range(2 * steps_per_s):
        mujoco.mj_step(model, data)
    h0 = data.qpos[2]
    feet0 = np.array([data.site(s).xpos[:2] for s in C.FOOT_SITES])
    heights = []
    for _ in range(5 * steps_per_s):
        mujoco.mj_step(model, data)
        heights.append(data.qpos[2])
    drift = np.abs(np.array(heights) - h0).max()
    slip = np.linalg.norm(np.array([data.site(s).xpos[:2] for s in C.FOOT_SITES]) - feet0, axis=1).max()
    print(f"settled height {h0:.4f} m, drift {drift * 1e3:.2f} mm, foot slip {slip * 1e3:.2f} mm")
    assert drift < 5e-3 and slip < 5e-3
    assert abs(data.qpos[2] - C.NOMINAL_BASE_HEIGHT) < 0.005
    assert sum(w.number for w in data.warning) == 0


def test_spawn_height_puts_feet_on_the_ground(model):
    data = default_data(model)
    bottoms = [data.geom(g).xpos[2] - model.geom(g).size[0] for g in C.FOOT_GEOMS]
    assert min(bottoms) == pytest.approx(0.0, abs=0.002)


def test_ee_ready_pose_in_front_of_and_above_shoulder(model):
    data = default_data(model)
    ee, shoulder = data.site(C.EE_SITE).xpos, data.site(C.SHOULDER_SITE).xpos
    assert ee[0] > shoulder[0] and ee[2] > shoulder[2]


def test_masses_limits_and_gains_as_listed(model):
    assert sum(model.body_mass) == pytest.approx(C.TOTAL_MASS, rel=0.01)
    assert model.body("base").mass[0] == pytest.approx(C.TORSO_MASS)
    for leg in C.FEET:
        for link, mass in C.LEG_LINK_MASSES.items():
            assert model.body(f"{leg}_{link}").mass[0] == pytest.approx(mass)
    for link, mass in C.ARM_LINK_MASSES.items():
        assert model.body(link).mass[0] == pytest.approx(mass)
    for i, name in enumerate(C.JOINT_NAMES):
        np.testing.assert_allclose(model.joint(name).range, C.JOINT_LIMITS[i])
        act = model.actuator(name)
        np.testing.assert_allclose(act.forcerange, [-C.TORQUE_LIMITS[i], C.TORQUE_LIMITS[i]])
        np.testing.assert_allclose(act.ctrlrange, C.JOINT_LIMITS[i])
        assert act.gainprm[0] == C.KP[i] and act.biasprm[1] == -C.KP[i] and act.biasprm[2] == -C.KD[i]
        assert model.joint(name).armature[0] == C.ARMATURE[i]


def _geom_class(model, g):
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
    body = model.body(model.geom_bodyid[g]).name
    if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
        return "visual"
    if name == "floor":
        return "ground"
    if name in C.FOOT_GEOMS:
        return "foot"
    if body in C.ARM_CONTACT_BODIES:
        return "arm"
    return "torso" if body == "base" else "leg"


def test_contacts_only_where_they_matter(model):
    pairs = set()
    for g1 in range(model.ngeom):
        for g2 in range(g1 + 1, model.ngeom):
            if model.geom_bodyid[g1] == model.geom_bodyid[g2]:
                continue
            c1, c2 = model.geom_contype, model.geom_conaffinity
            if (c1[g1] & c2[g2]) or (c1[g2] & c2[g1]):
                pairs.add(tuple(sorted((_geom_class(model, g1), _geom_class(model, g2)))))
    expected = {("ground", "torso"), ("ground", "leg"), ("foot", "ground"), ("arm", "ground"),
                ("arm", "torso"), ("arm", "leg"), ("arm", "foot")}
    assert pairs == expected


def _settled_contact_force(model, settle_s=3.0, average_s=1.0):
    """Sum of the normal contact forces [N] standing under PD at the default pose, averaged over ``average_s``
    after ``settle_s`` (the residual bounce averages out)."""
    data = default_data(model)
    for _ in range(round(settle_s / model.opt.timestep)):
        mujoco.mj_step(model, data)
    f, samples = np.zeros(6), []
    for _ in range(round(average_s / model.opt.timestep)):
        mujoco.mj_step(model, data)
        total = 0.0
        for i in range(data.ncon):
            mujoco.mj_contactForce(model, data, i, f)
            total += f[0]
        samples.append(total)
    return float(np.mean(samples))


def test_gravity_compensation_cancels_the_arm_weight_but_never_a_payload():
    """Standing still the feet carry the weight M g; with the arm's gravcomp (CPU recipe) M g - m_arm g, and
    a payload m_p at the EE adds m_p g in both cases (its body is not compensated)."""
    from robots.spec import robot_spec

    g, payload = 9.81, 2.0
    plain = robot_spec(R, False, 1.0, 0.0).compile()
    total_mass = plain.body_subtreemass[plain.body(R.base_body).id]
    arm_mass = plain.body_subtreemass[plain.body(R.arm_base_body).id]
    assert 8.0 < arm_mass < 12.0  # the listed DynaArm-like arm (~10 kg), nominal payload 0 kg
    for fraction, expected in ((0.0, total_mass * g), (1.0, (total_mass - arm_mass) * g)):
        for extra in (0.0, payload):
            model = robot_spec(R, False, 1.0, fraction).compile()
            model.body_mass[model.body(R.ee_payload_body).id] = extra
            assert _settled_contact_force(model) == pytest.approx(expected + extra * g, rel=2e-3), (fraction, extra)
