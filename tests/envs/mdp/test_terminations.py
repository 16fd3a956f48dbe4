"""Termination terms against hand-worked cases on constructed states; the manager's combination (falls,
time-outs, a fall on the last step, diverged envs) and its per-term log; the settings that set the default
terms' parameters (the short form saved configs use) and the load-time checks of a listed term."""

from types import SimpleNamespace as NS

import pytest
import torch

from cfg import ConfigError, from_dict
from envs import lie
from envs.env_cfg import TerminationsCfg, TerminationTermCfg
from envs.mdp import terminations as T
from envs.mdp.terminations import TerminationManager
from envs.tasks import load_task

CPU = torch.device("cpu")


def make_env(roll=(0.0,), pitch=(0.0,), height=(0.5,), torso_force=(0.0,), length=(0,), floating=True):
    """Constructed state of len(roll) envs (torso yawed 0.3 rad), episodes of at most 5 steps."""
    n = len(roll)
    quat = lie.quat_from_euler_xyz(torch.tensor(roll), torch.tensor(pitch), torch.full((n,), 0.3))
    robot = NS(base_quat_w=quat, base_height=torch.tensor(height), torso_contact_force=torch.tensor(torso_force))
    return NS(robot=robot, scene=NS(floating_base=floating), episode_length=torch.tensor(length), max_episode_length=5,
              num_envs=n)


@pytest.mark.parametrize("term,params,state,fell", [
    (T.base_tilt, {"max_roll_pitch": 1.0}, {"roll": (0.99,)}, False),
    (T.base_tilt, {"max_roll_pitch": 1.0}, {"roll": (-1.01,)}, True),
    (T.base_tilt, {"max_roll_pitch": 1.0}, {"pitch": (1.01,)}, True),
    (T.base_tilt, {"max_roll_pitch": 0.5}, {"pitch": (-0.6,)}, True),
    (T.torso_contact, {"threshold": 1.0}, {"torso_force": (0.9,)}, False),
    (T.torso_contact, {"threshold": 1.0}, {"torso_force": (1.1,)}, True),
    (T.base_height, {"min_height": 0.25}, {"height": (0.24,)}, True),
    (T.base_height, {"min_height": 0.25}, {"height": (0.26,)}, False),
    (T.base_height, {"min_height": 0.40}, {"height": (0.30,)}, True),
    (T.time_out, {}, {"length": (4,)}, False),
    (T.time_out, {}, {"length": (5,)}, True),
])
def test_terms_by_hand(term, params, state, fell):
    assert term(make_env(**state), **params).tolist() == [fell]


def test_a_welded_torso_never_falls():
    fallen = dict(roll=(2.0,), height=(0.0,), torso_force=(100.0,), length=(5,), floating=False)
    env = make_env(**fallen)
    for term, params in ((T.base_tilt, {"max_roll_pitch": 1.0}), (T.torso_contact, {"threshold": 1.0}),
                         (T.base_height, {"min_height": 0.25})):
        assert term(env, **params).tolist() == [False]
    assert T.time_out(env).tolist() == [True]  # its episodes still time out


def test_manager_combines_falls_and_time_outs_and_logs_which_term_ended_each_episode():
    # env 0 too low but diverged (valid False): neither; env 1 times out; env 2 tilts over on its last step: a
    # termination, not a time-out; env 3 neither; env 4 too low and touching
    env = make_env(roll=(0.0, 0.0, 1.5, 0.0, 0.0), pitch=(0.0,) * 5, height=(0.1, 0.5, 0.5, 0.5, 0.2),
                   torso_force=(0.0, 0.0, 0.0, 0.0, 5.0), length=(2, 5, 5, 3, 1))
    manager = TerminationManager(TerminationsCfg(), 5, CPU)
    assert manager.term_names == ["torso_contact", "base_tilt", "base_height", "time_out"]
    valid = torch.tensor([False, True, True, True, True])
    terminated, time_out = manager.compute(env, valid)
    assert terminated.tolist() == [False, False, True, False, True]
    assert time_out.tolist() == [False, True, False, False, False]
    log = manager.reset(torch.tensor([1, 2, 4]))  # the three episodes that end: by time-out, tilt, height+contact
    assert {k: round(float(v), 6) for k, v in log.items()} == {
        "termination/torso_contact": 0.333333, "termination/base_tilt": 0.333333,
        "termination/base_height": 0.333333, "termination/time_out": 0.333333}
    assert manager.reset(torch.tensor([], dtype=torch.long)) == {}


def test_the_settings_are_the_default_terms_parameters():
    effective = TerminationsCfg(min_base_height=0.4, max_roll_pitch=0.5, contact_force=2.0).effective_terms()
    assert {k: dict(t.params) for k, t in effective.items()} == {
        "torso_contact": {"threshold": 2.0}, "base_tilt": {"max_roll_pitch": 0.5}, "base_height": {"min_height": 0.4},
        "time_out": {}}
    assert [t.time_out for t in effective.values()] == [False, False, False, True]
    assert "torso_contact" not in TerminationsCfg(torso_contact=False).effective_terms()
    # a run's saved config of the settings only loads with the default terms and means the same
    saved = from_dict(TerminationsCfg, {"torso_contact": True, "max_roll_pitch": 1.0, "min_base_height": 0.4,
                                        "contact_force": 1.0})
    assert dict(saved.effective_terms()["base_height"].params) == {"min_height": 0.4}
    # a term under another name sets its parameters itself; one of the default names takes them from the settings
    extra = TerminationsCfg(terms={**TerminationsCfg().terms, "low": TerminationTermCfg("base_height", {"min_height": 0.1})})
    assert dict(extra.effective_terms()["low"].params) == {"min_height": 0.1}
    with pytest.raises(ValueError, match=r"env.terminations.terms.base_height.params.min_height is set by "
                                         r"env.terminations.min_base_height: set that instead"):
        TerminationsCfg(terms={"base_height": TerminationTermCfg(params={"min_height": 0.3})})


def test_the_documented_overrides_set_the_terms():
    cfg = load_task("anymal_d_arm_stand", ["env.terminations.min_base_height=0.33", "env.terminations.torso_contact=false",
                                           "env.terminations.terms.ee_low={func: base_height, params: {min_height: 0.1}}"])
    terms = cfg.env.terminations.effective_terms()
    assert list(terms) == ["base_tilt", "base_height", "time_out", "ee_low"]
    assert terms["base_height"].params["min_height"] == 0.33 and terms["ee_low"].params["min_height"] == 0.1


def test_a_bad_term_field_fails_at_load():
    with pytest.raises(ConfigError, match="unknown key 'timeout'.*did you mean 'time_out'"):
        load_task("anymal_d_arm_stand", ["env.terminations.terms.extra={func: time_out, timeout: true}"])
