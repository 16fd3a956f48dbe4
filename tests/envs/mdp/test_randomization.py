"""Randomization terms against hand-worked numbers on a constructed env (a recording physics backend, 2 envs):
what each term writes and where it goes, the modes (reset, post_reset, interval, step, startup), the order of
the draws from the env's generator (the contract that keeps seeded runs identical), the settings that set the
default terms (the short form saved configs use) and the load-time checks."""

import math
from types import SimpleNamespace as NS

import pytest
import torch

from cfg import ConfigError, from_dict
from envs import lie
from envs.env_cfg import EventTermCfg, RandomizationCfg
from envs.mdp import randomization as R
from envs.mdp.actions import TargetDelay
from envs.mdp.randomization import EventManager, RandomizedState
from envs.tasks import load_task

DT = 0.02
NOMINAL_MU, NOMINAL_MASS = 0.8, 3.0
UPRIGHT = torch.tensor([[1.0, 0.0, 0.0, 0.0]] * 2)


class FakeBackend:
    """Records what the terms ask of a physics backend (2 envs, nv = 7; every body 3 kg, friction 0.8)."""

    def __init__(self):
        self.num_envs, self.device = 2, torch.device("cpu")
        self.model = NS(geom_friction=torch.full((10, 3), NOMINAL_MU).numpy(),
                        body_mass=torch.full((5,), NOMINAL_MASS).numpy(), nv=7)
        self.wrenches, self.qvel_changes, self.frictions, self.masses = [], [], [], []

    def set_external_wrench(self, bodies, wrench):
        self.wrenches.append((bodies.tolist(), wrench.clone()))

    def add_qvel(self, ids, delta):
        self.qvel_changes.append((ids.tolist(), delta.clone()))

    def set_geom_friction(self, ids, geoms, mu):
        self.frictions.append((ids.tolist(), geoms.tolist(), mu.clone()))

    def set_body_mass(self, ids, body, mass):
        self.masses.append((ids.tolist(), body, mass.clone()))


def make_env(seed=0, floating=True, quat=UPRIGHT):
    """2 envs: feet geoms 0 and 1, torso body 1, EE payload body 4."""
    backend = FakeBackend()
    env = NS(backend=backend, gen=torch.Generator().manual_seed(seed), device=torch.device("cpu"), num_envs=2,
             step_dt=DT, scene=NS(foot_geoms=torch.tensor([0, 1]), base_body=1, ee_payload_body=4, floating_base=floating),
             robot=NS(base_quat_w=quat), target_delay=TargetDelay(0, 0, 4, 2, 3, "cpu"))
    env.randomized = RandomizedState(backend, env.scene.foot_geoms, env.scene.base_body)
    return env


def manager(env, **settings) -> EventManager:
    return EventManager(RandomizationCfg(**settings), env)


ALL = torch.arange(2)


def test_reset_terms_write_their_values_to_the_state_and_the_model():
    env = make_env()
    manager(env, foot_friction=(0.7, 0.7), foot_dynamic_friction=(0.4, 0.4), ee_mass=(1.5, 1.5),
            torso_mass_delta=(2.0, 2.0)).reset(torch.tensor([1]))
    s, b = env.randomized, env.backend
    assert s.friction.tolist() == [[pytest.approx(NOMINAL_MU)] * 2, [pytest.approx(0.7)] * 2]  # env 0: nominal
    assert s.dynamic_friction[1].tolist() == [pytest.approx(0.4)] * 2
    ids, geoms, mu = b.frictions[0]
    assert ids == [1] and geoms == [0, 1] and mu.tolist() == [[pytest.approx(0.7)] * 2]
    assert s.ee_mass.tolist() == [0.0, 1.5] and s.torso_mass_delta.tolist() == [0.0, 2.0]
    # the payload is the EE body's mass; the torso's is its nominal 3 kg + 2 kg
    assert [(ids, body, m.tolist()) for ids, body, m in b.masses] == [([1], 4, [1.5]), ([1], 1, [5.0])]


def test_null_ranges_keep_the_model_and_a_welded_torso_keeps_its_mass():
    env = make_env(floating=False)
    manager(env, foot_friction=None, foot_dynamic_friction=None).reset(ALL)
    s = env.randomized
    assert s.friction.tolist() == [[pytest.approx(NOMINAL_MU)] * 2] * 2 and torch.equal(s.dynamic_friction, s.friction)
    assert [body for _, body, _ in env.backend.masses] == [4]  # the payload only
    assert s.torso_mass_delta.tolist() == [0.0, 0.0]


def test_the_draws_come_in_list_order_from_the_env_generator():
    """One reset of 2 envs with the default terms: friction U(0.5, 1.2) (2, 2), U(0.3, 1.2) (2, 2), payload
    U(0, 1.8) (2,), torso U(-10, 10) (2,), the torso then EE wrench's off time U(1, 5) (2,) each, the push's
    time U(4, 8) (2,) -- replayed here from a generator of the same seed."""
    env = make_env(seed=5)
    m = manager(env)
    m.reset(ALL)
    g = torch.Generator().manual_seed(5)
    u = lambda *shape: torch.rand(shape, generator=g)  # noqa: E731
    s = env.randomized
    torch.testing.assert_close(s.friction, 0.5 + 0.7 * u(2, 2))
    torch.testing.assert_close(s.dynamic_friction, 0.3 + 0.9 * u(2, 2))
    torch.testing.assert_close(s.ee_mass, 1.8 * u(2))
    torch.testing.assert_close(s.torso_mass_delta, -10.0 + 20.0 * u(2))
    torch.testing.assert_close(s.torso_wrench.time_left, 1.0 + 4.0 * u(2))
    torch.testing.assert_close(s.ee_force.time_left, 1.0 + 4.0 * u(2))
    torch.testing.assert_close(m.time_left["push"], 4.0 + 4.0 * u(2))
    assert torch.equal(torch.rand(3, generator=env.gen), u(3))  # nothing else was drawn


def test_pushes_come_every_interval_with_the_angular_part_in_the_body_frame():
    yaw90 = lie.quat_from_euler_xyz(torch.zeros(2), torch.zeros(2), torch.full((2,), math.pi / 2))
    env = make_env(quat=yaw90)
    m = manager(env, push_interval_range=(0.1, 0.1), push_lin_vel=0.3, push_ang_vel=0.4, wrench_off_range=(100.0, 100.0))
    m.reset(ALL)
    pushed = []
    for k in range(12):
        m.step()
        if len(env.backend.qvel_changes) > len(pushed):
            pushed.append(k)
    assert pushed == [4, 9]  # every 0.1 s = 5 control steps (the first after 5 steps: k = 4)
    ids, delta = env.backend.qvel_changes[-1]
    push = env.randomized.push  # world frame (dv, dw) of the last push
    assert ids == [0, 1] and (push[:, :3].abs() <= 0.3).all() and (push[:, 3:].abs() <= 0.4).all()
    torch.testing.assert_close(delta[:, :3], push[:, :3])  # the free joint's linear velocity is in the world frame
    # its angular velocity is in the body frame: with the torso turned 90 deg about z, w_B = (w_y, -w_x, w_z)
    torch.testing.assert_close(delta[:, 3:6], torch.stack((push[:, 4], -push[:, 3], push[:, 5]), -1), atol=1e-6, rtol=0)
    assert (delta[:, 6:] == 0).all()
    assert env.randomized.push_age.tolist() == [pytest.approx(2 * DT)] * 2  # two steps since the push at k = 9


def test_push_speed_is_exact_and_horizontal():
    env = make_env(seed=1)
    m = manager(env, push_lin_speed=0.5, push_interval_range=(0.02, 0.02), wrench_off_range=(100.0, 100.0))
    m.reset(ALL)
    m.step()
    torch.testing.assert_close(env.randomized.push[:, :3].norm(dim=-1), torch.full((2,), 0.5))
    assert (env.randomized.push[:, 2] == 0).all()


def test_a_welded_torso_is_never_pushed():
    env = make_env(floating=False)
    m = manager(env, push_interval_range=(0.02, 0.02))
    m.reset(ALL)
    for _ in range(3):
        m.step()
    assert env.backend.qvel_changes == [] and env.randomized.push_age.min() > 1e8


def test_wrenches_switch_on_and_off_at_their_bodies():
    """Off for 0.02 s (one step) from the reset, then on for 0.1 s (5 steps) with a new value, off for one step,
    on again."""
    env = make_env(seed=2)
    m = manager(env, wrench_off_range=(0.02, 0.02), wrench_on_range=(0.1, 0.1), torso_force=50.0, torso_torque=20.0,
                ee_force=3.0, push_interval_range=(100.0, 100.0))
    m.reset(ALL)
    on = []
    for _ in range(7):
        m.step()
        on.append(bool(env.randomized.torso_wrench.on.all() and env.randomized.ee_force.on.all()))
        (torso_body, torso), (ee_body, ee) = env.backend.wrenches[-2:]
        assert torso_body == [1] and ee_body == [4]  # the torso's at the base body, the EE force at the EE body
        torch.testing.assert_close(torso[:, 0], env.randomized.torso_wrench.value)
        torch.testing.assert_close(ee[:, 0, :3], env.randomized.ee_force.value)
        assert (ee[:, 0, 3:] == 0).all()
    assert on == [True] * 5 + [False, True]  # float32: 5 steps of 0.02 s reach 0.1 s within 1e-6 s
    m.reset(ALL)
    m.step()
    value = env.randomized.torso_wrench.value
    assert (value[:, :3].abs() <= 50).all() and (value[:, 3:].abs() <= 20).all() and value.abs().min() > 0
    assert (env.randomized.ee_force.value.abs() <= 3).all()


def test_a_welded_torso_takes_no_wrench_but_the_ee_force():
    env = make_env(floating=False)
    m = manager(env, wrench_off_range=(0.02, 0.02))
    m.reset(ALL)
    m.step()
    assert [bodies for bodies, _ in env.backend.wrenches] == [[4]] and not env.randomized.torso_wrench.on.any()


def test_payload_zero_probability_gives_no_payload_that_often():
    env = make_env(seed=3)
    env.randomized.ee_mass = torch.zeros(40000)
    R.ee_payload(env, torch.arange(40000), mass_range=(0.5, 1.5), zero_probability=0.25)
    mass = env.randomized.ee_mass
    zero = mass == 0.0
    # Bernoulli(0.25) over 40000 draws: std sqrt(0.25 * 0.75 / 40000) = 0.0022; the rest U(0.5, 1.5), mean 1.0
    assert abs(zero.float().mean().item() - 0.25) < 0.01
    assert mass[~zero].min() >= 0.5 and mass[~zero].max() <= 1.5 and abs(mass[~zero].mean().item() - 1.0) < 0.01
    R.ee_payload(env, torch.arange(8), mass_range=(0.5, 1.5), zero_probability=1.0)
    assert (mass[:8] == 0).all()
    with pytest.raises(ValueError, match="ee_mass_zero_prob must be in"):
        RandomizationCfg(ee_mass_zero_prob=1.5)


def test_action_latency_widens_the_delay_line_and_draws_after_the_new_state():
    env = make_env(seed=4)
    m = manager(env, latency_steps=(1, 2))
    assert env.target_delay.max_extra == 2 and env.target_delay.queue.shape[0] == 0 + 2 + 2
    m.reset(ALL)
    assert env.target_delay.extra.tolist() == [0, 0]  # drawn in post_reset, after the env's new state
    g = torch.Generator().manual_seed(4)
    torch.rand(2 * 2 * 2 + 2 * 5, generator=g)  # the reset's draws: friction (2 x 4), payload, torso, 3 timers
    m.post_reset(ALL)
    assert env.target_delay.extra.tolist() == torch.randint(1, 3, (2,), generator=g).tolist()
    assert "action_latency" not in manager(make_env()).term_names  # latency_steps null: left out


def test_startup_terms_run_once():
    env = make_env()
    fixed = EventTermCfg("startup", func="foot_friction", params={"static_range": (0.6, 0.6)})
    m = EventManager(RandomizationCfg(terms={"fixed_friction": fixed}), env)
    assert env.randomized.friction.tolist() == [[pytest.approx(NOMINAL_MU)] * 2] * 2
    m.startup()
    assert env.randomized.friction.tolist() == [[pytest.approx(0.6)] * 2] * 2
    m.reset(ALL)
    m.step()
    assert len(env.backend.frictions) == 1


def test_disabled_randomization_runs_nothing():
    env = make_env()
    m = manager(env, enabled=False)
    m.startup()
    m.reset(ALL)
    m.step()
    b = env.backend
    assert m.terms == [] and b.wrenches == b.qvel_changes == b.frictions == b.masses == []


def test_the_settings_are_the_default_terms_parameters():
    cfg = RandomizationCfg(push_lin_vel=1.0, push_interval_range=(3.0, 6.0), wrench_on_range=(0.5, 0.5),
                           latency_steps=(0, 1))
    terms = cfg.effective_terms()
    assert list(terms) == ["foot_friction", "ee_payload", "torso_mass", "torso_wrench", "ee_force", "push",
                           "action_latency"]
    assert dict(terms["push"].params) == {"lin_vel": 1.0, "ang_vel": 0.2, "lin_speed": None}
    assert terms["push"].interval_range_s == (3.0, 6.0)
    assert terms["torso_wrench"].params["on_range_s"] == terms["ee_force"].params["on_range_s"] == (0.5, 0.5)
    assert dict(terms["action_latency"].params) == {"steps": (0, 1)} and terms["action_latency"].mode == "post_reset"
    # a saved config of today (the settings only) loads with the default terms and means the same
    saved = from_dict(RandomizationCfg, {"enabled": True, "push_lin_vel": 1.0, "push_interval_range": [3.0, 6.0],
                                         "wrench_on_range": [0.5, 0.5], "latency_steps": [0, 1]})
    assert saved.effective_terms() == terms
    with pytest.raises(ValueError, match=r"env.randomization.terms.push.params.lin_vel is set by "
                                         r"env.randomization.push_lin_vel"):
        RandomizationCfg(terms={"push": EventTermCfg("interval", params={"lin_vel": 1.0})})
    with pytest.raises(ValueError, match=r"env.randomization.terms.push.interval_range_s is set by "
                                         r"env.randomization.push_interval_range"):
        RandomizationCfg(terms={"push": EventTermCfg("interval", interval_range_s=(1.0, 2.0))})


def test_the_documented_overrides_set_the_terms():
    cfg = load_task("anymal_d_arm_stand", ["env.randomization.push_lin_vel=1.0",
                                           "env.randomization.push_interval_range=[3.0, 6.0]",
                                           "env.randomization.terms.kick={mode: interval, func: push, "
                                           "interval_range_s: [10.0, 20.0], params: {lin_vel: 2.0, ang_vel: 0.0}}"])
    terms = cfg.env.randomization.effective_terms()
    assert terms["push"].params["lin_vel"] == 1.0 and terms["push"].interval_range_s == (3.0, 6.0)
    assert terms["kick"].interval_range_s == (10.0, 20.0) and dict(terms["kick"].params) == {"lin_vel": 2.0, "ang_vel": 0.0}


@pytest.mark.parametrize("term,message", [
    ("{mode: every, func: push}", r"unknown choice 'every'"),
    ("{mode: interval, func: push, params: {lin_vel: 1.0, ang_vel: 0.0}}",
     r"env.randomization.terms.extra.interval_range_s must be \[low, high\] \[s\] with 0 <= low <= high"),
    ("{mode: reset, func: foot_friction, interval_range_s: [1.0, 2.0], params: {static_range: null}}",
     r"env.randomization.terms.extra.interval_range_s is for the interval mode, not reset"),
])
def test_a_bad_mode_or_interval_fails_at_load(term, message):
    with pytest.raises(ConfigError, match=message):
        load_task("anymal_d_arm_stand", [f"env.randomization.terms.extra={term}"])
