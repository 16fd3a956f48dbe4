"""MuJoCo Warp backend on Warp's CPU device: parity with the CPU MuJoCo backend.

Tolerances: MuJoCo Warp computes in float32 and its solver differs in detail from MuJoCo's float64
Newton solver, so trajectories separate slowly. For a standing robot under small random actions, after
50 control steps (400 substeps, 1 s) the difference measured here is 1.0e-6 m in base position, 2.7e-6 rad
in the joints, 2.6e-6 m/s in base velocity, 2.8e-6 m at the sites and 1.5e-3 N in the foot contact forces:
float32 round-off accumulated over 400 steps. The bounds below leave a factor of ~100 for other CPUs and
Warp versions, well below anything the MDP could notice (1 mm, 0.01 rad, 0.1 N). Observations, rewards
and terminations of the env on both backends agree to the same order.
"""

import mujoco
import mujoco_warp  # noqa: F401 -- a pinned dependency: a missing install fails here, it is not skipped
import numpy as np
import pytest
import torch

import robots
from envs.tasks import load_task
from envs.env import LocoManipEnv
from envs.physics import MujocoCpuBackend, make_backend

R = robots.ANYMAL_D_ARM
N = 3


def standing(model, n):
    qpos = torch.zeros(n, model.nq, dtype=torch.float64)
    qpos[:, 2], qpos[:, 3] = R.spawn_base_height, 1.0
    qpos[:, 7:] = torch.tensor(R.default_joint_pos, dtype=torch.float64)
    return qpos, torch.zeros(n, model.nv, dtype=torch.float64)


@pytest.fixture(scope="module")
def backends():
    model = mujoco.MjModel.from_xml_path(R.xml_path)
    cpu, warp = MujocoCpuBackend(model, N, nthread=1), make_backend("warp", model, N, device="cpu")
    for b in (cpu, warp):
        b.reset(torch.arange(N), *standing(model, N))
    return model, cpu, warp


def test_states_match_after_50_control_steps(backends):
    model, cpu, warp = backends
    g = torch.Generator().manual_seed(0)
    default = torch.tensor(R.default_joint_pos)
    for _ in range(50):
        targets = default + 0.05 * torch.randn(N, 18, generator=g)  # held PD targets near the default pose
        cpu.step(targets, 8)
        warp.step(targets, 8)
    qa, qb = cpu.state.qpos, warp.state.qpos
    base = (qa[:, :3] - qb[:, :3]).abs().max().item()
    joints = (qa[:, 7:] - qb[:, 7:]).abs().max().item()
    vel = (cpu.state.qvel[:, :3] - warp.state.qvel[:, :3]).abs().max().item()
    assert base < 1e-4, f"base position differs by {base:.2e} m"
    assert joints < 3e-4, f"joints differ by {joints:.2e} rad"
    assert vel < 3e-4, f"base velocity differs by {vel:.2e} m/s"
    site = (cpu.state.site_pos - warp.state.site_pos).abs().max().item()
    assert site < 3e-4, f"site positions differ by {site:.2e} m"
    force_a, force_b = cpu.state.sensordata[:, 3:16:4], warp.state.sensordata[:, 3:16:4]
    assert (force_a - force_b).abs().max() < 0.1, (force_a, force_b)


def test_subset_reset_and_parameters(backends):
    model, _, warp = backends
    before = warp.state.qpos.clone()
    qpos, qvel = standing(model, 1)
    qpos[0, 0] = 0.5
    warp.reset(torch.tensor([1]), qpos, qvel)
    assert torch.equal(warp.state.qpos[0], before[0]) and torch.equal(warp.state.qpos[2], before[2])
    assert warp.state.qpos[1, 0].item() == pytest.approx(0.5)
    base = model.body(R.base_body).id
    warp.set_body_mass(torch.tensor([2]), base, torch.tensor([model.body_mass[base] + 5.0]))
    assert warp.get_model(2).body_mass[base] == pytest.approx(model.body_mass[base] + 5.0, rel=1e-6)
    assert warp.get_model(0).body_mass[base] == pytest.approx(model.body_mass[base], rel=1e-6)


def test_env_on_both_backends_agrees():
    overrides = ["env.sim.num_envs=2", "env.randomization.enabled=false"]
    with pytest.raises(ValueError, match="pgs is not in MuJoCo Warp"):  # MuJoCo Warp has no PGS solver
        load_task("anymal_d_arm_stand", ["env.sim.backend=warp", "env.sim.solver=pgs"])
    envs_ = [LocoManipEnv(load_task("anymal_d_arm_stand", [*overrides, f"env.sim.backend={b}"]).env)
             for b in ("mujoco", "warp")]
    outs = []
    for env in envs_:
        obs = env.reset()
        g = torch.Generator().manual_seed(1)
        rewards = []
        for _ in range(10):
            obs, reward, _, terminated, _, _ = env.step(0.1 * torch.randn(2, 18, generator=g))
            rewards.append(reward)
        outs.append((obs["policy"], torch.stack(rewards), terminated))
    (obs_a, rew_a, term_a), (obs_b, rew_b, term_b) = outs
    np.testing.assert_allclose(obs_a.numpy(), obs_b.numpy(), atol=1e-3, rtol=1e-3)
    np.testing.assert_allclose(rew_a.numpy(), rew_b.numpy(), atol=1e-4, rtol=1e-3)
    assert torch.equal(term_a, term_b)
