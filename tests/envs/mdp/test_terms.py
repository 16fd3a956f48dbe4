"""The shape the four managers of configured terms share (envs.mdp.terms.TermManager): terms resolved and
checked when built, found by name (the closest names otherwise), parameters changed and checked the same way,
log entries at reset; class terms only where the manager builds them."""

import pytest
import torch

from envs import LocoManipEnv
from envs.env_cfg import ObservationTermCfg
from envs.mdp import observations, randomization
from envs.mdp.observations import ObservationManager
from envs.mdp.randomization import EventManager
from envs.mdp.reward_manager import RewardManager
from envs.mdp.terminations import TerminationManager
from envs.mdp.terms import Term, TermManager, resolve_term, term_functions
from envs.tasks import load_task

CPU = torch.device("cpu")
BUILD = {  # each manager from its section of a loaded config (randomization's class terms are built with an env)
    "rewards": lambda cfg, env: RewardManager(dict(cfg.rewards), 0.02, 2, CPU),
    "observations": lambda cfg, env: ObservationManager(cfg.observations, torch.Generator()),
    "terminations": lambda cfg, env: TerminationManager(cfg.terminations, 2, CPU),
    "randomization": lambda cfg, env: EventManager(cfg.randomization, env),
}


@pytest.fixture(scope="module")
def env():
    return LocoManipEnv(load_task("anymal_d_arm_stand", ["env.sim.num_envs=2"]).env)


SECTIONS = {"rewards": "rewards.", "observations": "observations.groups.", "terminations": "terminations.terms.",
            "randomization": "randomization.terms."}


@pytest.mark.parametrize("attr", list(SECTIONS))
def test_every_manager_has_the_shape(env, attr):
    manager = getattr(env, attr)
    assert isinstance(manager, TermManager) and manager.terms
    assert manager.term_names == [t.name for t in manager.terms]
    for term in manager.terms:
        assert isinstance(term, Term) and callable(term.func) and term.where.startswith(SECTIONS[attr])
    first = manager.terms[0]
    assert manager.term(first.name) is first
    with pytest.raises(ValueError, match=rf"no term '{first.name}x'; closest: \['{first.name}'"):
        manager.term(first.name + "x")
    assert isinstance(manager.reset(torch.arange(2)), dict)


@pytest.mark.parametrize("manager,override,message", [
    ("rewards", "rewards.loco.terms.extra={weight: 1.0, func: base_heigth_exp}",
     r"rewards.loco.terms.extra: no term function 'base_heigth_exp' in envs.mdp.rewards; closest: \['base_height_exp'"),
    ("observations", "observations.groups.policy.extra={func: joint_pos, params: {joint: arm}}",
     r"observations.groups.policy.extra: 'joint_pos' has no parameter 'joint'; valid: \['joints'\]"),
    ("terminations", "terminations.terms.extra={func: base_heigth}",
     r"terminations.terms.extra: no term function 'base_heigth' in envs.mdp.terminations; closest: \['base_height'"),
    ("terminations", "terminations.terms.extra={func: base_height}",
     r"terminations.terms.extra: 'base_height' needs parameters \['min_height'\]$"),
    ("terminations", "terminations.terms.extra={func: base_height, params: {min_hieght: 0.3}}",
     r"terminations.terms.extra: 'base_height' has no parameter 'min_hieght'; valid: \['min_height'\]$"),
    ("randomization", "randomization.terms.extra={mode: reset, func: foot_fricton}",
     r"randomization.terms.extra: no term function 'foot_fricton' in envs.mdp.randomization; closest: \['foot_friction'"),
    ("randomization", "randomization.terms.extra={mode: reset, func: torso_mass}",
     r"randomization.terms.extra: 'torso_mass' needs parameters \['delta_range'\]$"),
    ("randomization", "randomization.terms.extra={mode: step, func: EeForce, params: {force: 1.0, on_range_s: [1, 2], "
                      "off_range_s: [1, 2], torque: 1.0}}",
     r"randomization.terms.extra: 'EeForce' has no parameter 'torque'; valid: \['force', 'on_range_s', 'off_range_s'\]$"),
])
def test_a_listed_term_is_checked_in_one_line_when_its_manager_is_built(env, manager, override, message):
    cfg = load_task("anymal_d_arm_stand", [f"env.{override}"]).env
    with pytest.raises(ValueError, match=message):
        BUILD[manager](cfg, env)


def test_set_params_is_checked_against_the_function(env):
    reward = env.rewards.term("loco/base_height_exp")
    env.rewards.set_params(reward, {"s": 0.3})
    assert reward.params == {"s": 0.3}
    with pytest.raises(ValueError, match="rewards.loco.terms.base_height_exp: 'base_height_exp' has no parameter 'width'"):
        env.rewards.set_params(reward, {"width": 0.3})
    env.rewards.set_params(reward, {})
    assert reward.params == {"s": 0.1}
    height = env.terminations.term("base_height")
    env.terminations.set_params(height, {"min_height": 0.3})
    assert height.params == {"min_height": 0.3} and height.cfg.params == {"min_height": 0.25}
    env.terminations.set_params(height, {})  # back to its configured parameters
    assert height.params == {"min_height": 0.25}


def test_class_terms_only_where_the_manager_builds_them(env):
    assert "TorsoWrench" in term_functions(randomization, classes=True)
    assert "TorsoWrench" not in term_functions(randomization) and "EventManager" not in term_functions(randomization, True)
    wrench = env.randomization.term("torso_wrench")
    assert isinstance(wrench.func, randomization.TorsoWrench) and wrench.params == {}
    with pytest.raises(ValueError, match="no term function 'TorsoWrench'"):
        resolve_term(randomization, "w", "TorsoWrench", {}, "rewards.x")
    # the manager's own arguments (a randomization function's ids) are not configurable parameters
    _, params = resolve_term(randomization, "push", None, {"lin_vel": 1.0, "ang_vel": 0.0}, "x", supplied=("ids",))
    assert params == {"lin_vel": 1.0, "ang_vel": 0.0}
    with pytest.raises(ValueError, match=r"'push' needs parameters \['ids', 'lin_vel', 'ang_vel'\]"):
        resolve_term(randomization, "push", None, {}, "x")


def test_a_term_written_elsewhere_is_found_by_its_module_path():
    class Manager(TermManager):
        module = observations

    m = Manager()
    term = m.add("gravity", ObservationTermCfg(func="envs.mdp.observations:projected_gravity"), "observations.x")
    assert term.func is observations.projected_gravity
    with pytest.raises(ValueError, match="cannot import 'envs.mdp.nowhere'"):
        m.add("g", ObservationTermCfg(func="envs.mdp.nowhere:projected_gravity"), "observations.x")
