"""The CPU MuJoCo backend: determinism across threads, subset resets, per-env parameters and wrenches."""

import mujoco
import numpy as np
import pytest
import torch

import robots
from envs.physics import MujocoCpuBackend

R = robots.ANYMAL_D_ARM
N = 6
DEFAULT = torch.tensor(R.default_joint_pos)


@pytest.fixture(scope="module")
def model():
    return mujoco.MjModel.from_xml_path(R.xml_path)


def standing_state(model, n, seed=0):
    """Default pose on the ground with small random joint offsets."""
    g = torch.Generator().manual_seed(seed)
    qpos = torch.zeros(n, model.nq, dtype=torch.float64)
    qpos[:, 2], qpos[:, 3] = R.spawn_base_height, 1.0
    qpos[:, 7:] = DEFAULT + 0.05 * (torch.rand(n, 18, generator=g, dtype=torch.float64) - 0.5)
    return qpos, torch.zeros(n, model.nv, dtype=torch.float64)


def make(model, nthread=1, n=N):
    backend = MujocoCpuBackend(model, n, nthread=nthread)
    qpos, qvel = standing_state(model, n)
    backend.reset(torch.arange(n), qpos, qvel)
    return backend


def run(backend, steps=20, seed=1):
    """Random targets around the default pose, 8 substeps each; returns the qpos history (float64)."""
    g = torch.Generator().manual_seed(seed)
    history = []
    for _ in range(steps):
        targets = DEFAULT + 0.3 * (torch.rand(backend.num_envs, 18, generator=g) - 0.5)
        backend.step(targets, 8)
        history.append(np.array(backend._qpos))
    return np.stack(history)


def test_bit_identical_for_1_and_2_threads(model):
    a = run(make(model, nthread=1))
    b = run(make(model, nthread=2))
    assert np.array_equal(a, b)
    assert np.abs(a[-1] - a[0]).max() > 1e-3  # the robots did move


def test_equals_a_plain_mj_step_loop(model):
    """One env of the batch equals one MjData stepped by mj_step with the same held targets."""
    backend = make(model)
    qpos, qvel = standing_state(model, N)
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:], data.ctrl[:] = qpos[2].numpy(), qvel[2].numpy(), qpos[2, 7:].numpy()
    targets = DEFAULT.repeat(N, 1) + 0.1
    for _ in range(5):
        backend.step(targets, 8)
        data.ctrl[:] = targets[2].numpy()
        for _ in range(8):
            mujoco.mj_step(model, data)
    np.testing.assert_array_equal(backend._qpos[2], data.qpos)
    mujoco.mj_forward(model, data)
    torch.testing.assert_close(backend.state.site_pos[2], torch.tensor(data.site_xpos, dtype=torch.float32))


def test_reset_subset_leaves_other_envs_untouched(model):
    ref, other = make(model), make(model)
    run(ref, steps=5)
    run(other, steps=5)
    ids = torch.tensor([1, 4])
    qpos, qvel = standing_state(model, 2, seed=7)
    other.reset(ids, qpos, qvel)
    a, b = run(ref, steps=10, seed=3), run(other, steps=10, seed=3)
    keep = [0, 2, 3, 5]
    assert np.array_equal(a[:, keep], b[:, keep])
    assert not np.array_equal(a[:, 1], b[:, 1])
    # the reset envs evolve exactly as envs of a fresh backend started from the same states
    fresh = MujocoCpuBackend(model, N, nthread=1)
    start_q, start_v = standing_state(model, N)
    start_q[ids], start_v[ids] = qpos, qvel
    fresh.reset(torch.arange(N), start_q, start_v)
    c = run(fresh, steps=10, seed=3)
    assert np.array_equal(b[:, ids.numpy()], c[:, ids.numpy()])


def test_reset_sets_the_given_state(model):
    backend = make(model)
    qpos, qvel = standing_state(model, 2, seed=9)
    qvel[:, 0] = 0.3
    backend.reset(torch.tensor([0, 3]), qpos, qvel)
    torch.testing.assert_close(backend.state.qpos[[0, 3]], qpos.float())
    torch.testing.assert_close(backend.state.qvel[[0, 3]], qvel.float())


def test_torso_mass_changes_only_that_env(model):
    ref, heavy = make(model), make(model)
    base = model.body(R.base_body).id
    new_mass = model.body_mass[base] + 10.0
    heavy.set_body_mass(torch.tensor([3]), base, torch.tensor([new_mass]))
    a, b = run(ref), run(heavy)
    assert np.array_equal(np.delete(a, 3, axis=1), np.delete(b, 3, axis=1))
    assert np.abs(a[:, 3] - b[:, 3]).max() > 1e-4
    assert heavy.get_model(3).body_mass[base] == pytest.approx(new_mass)
    assert heavy.get_model(2).body_mass[base] == pytest.approx(model.body_mass[base])
    # inertia scales with the mass
    ratio = heavy.get_model(3).body_inertia[base] / model.body_inertia[base]
    np.testing.assert_allclose(ratio, new_mass / model.body_mass[base])


def test_friction_changes_only_that_env(model):
    backend = make(model)
    feet = torch.tensor([model.geom(g).id for g in R.foot_geoms])
    backend.set_geom_friction(torch.tensor([1, 2]), feet, torch.tensor([[0.5, 0.6, 0.7, 0.8], [1.2, 1.1, 1.0, 0.9]]))
    np.testing.assert_allclose(backend.get_model(1).geom_friction[feet.numpy(), 0], [0.5, 0.6, 0.7, 0.8])  # per foot
    np.testing.assert_allclose(backend.get_model(2).geom_friction[feet.numpy(), 0], [1.2, 1.1, 1.0, 0.9])
    np.testing.assert_allclose(backend.get_model(0).geom_friction[feet.numpy(), 0], model.geom_friction[feet, 0])


def test_external_wrench_on_one_env(model):
    """An upward force on one env's torso moves only it; it equals MuJoCo's xfrc_applied semantics."""
    ref, pushed = make(model), make(model)
    base = model.body(R.base_body).id
    wrench = torch.zeros(N, 1, 6)
    wrench[5, 0, 2] = 300.0  # [N] up, at the torso COM
    pushed.set_external_wrench(torch.tensor([base]), wrench)
    a, b = run(ref, steps=10), run(pushed, steps=10)
    assert np.array_equal(a[:, :5], b[:, :5])
    assert b[-1, 5, 2] > a[-1, 5, 2] + 0.005  # lifted


def test_add_qvel_changes_velocity(model):
    """Two pushes of +0.5 and +1.0 m/s along x add up to 1.5 (one that set the velocity would leave 1.0); one
    substep of physics takes little of it; the other envs keep still."""
    backend = make(model)
    delta = torch.zeros(1, model.nv, dtype=torch.float64)
    delta[0, 0] = 0.5
    backend.add_qvel(torch.tensor([2]), delta)
    backend.add_qvel(torch.tensor([2]), 2.0 * delta)
    backend.step(DEFAULT.repeat(N, 1), 1)
    assert backend.state.qvel[2, 0] > 1.4 and abs(backend.state.qvel[0, 0]) < 0.05


def test_divergence_is_reported_per_env(model):
    backend = make(model)
    delta = torch.zeros(1, model.nv, dtype=torch.float64)
    delta[0, 10] = float("nan")
    backend.add_qvel(torch.tensor([4]), delta)
    diverged = backend.step(DEFAULT.repeat(N, 1), 8)
    assert diverged.tolist() == [False, False, False, False, True, False]


def test_unsorted_env_ids_are_rejected(model):
    backend = make(model)
    qpos, qvel = standing_state(model, 2)
    with pytest.raises(ValueError, match="sorted"):
        backend.reset(torch.tensor([3, 1]), qpos, qvel)
