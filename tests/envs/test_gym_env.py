"""gymnasium: ``gymnasium.make(id)`` is one env that gymnasium's own checker accepts; its episodes end as a
``gymnasium.Env``'s do (the last state's observation, then the caller resets); ``make_vec`` stays batched."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import envs  # noqa: F401 -- registers the tasks
from envs.gym_env import LocoManipGymEnv, LocoManipVectorEnv

UNBOUNDED = ("A Box observation space minimum value is -infinity", "A Box observation space maximum value is infinity")


def test_make_gives_one_env_that_passes_gymnasiums_checker():
    env = gymnasium.make("AnymalDArmStand-v0")
    assert isinstance(env.unwrapped, LocoManipGymEnv)
    assert env.observation_space["policy"].shape == (155,) and env.observation_space["privileged"].shape == (32,)
    assert env.action_space.shape == (18,) and env.action_space.high.max() == 1.0  # sigma_a
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    # seeded resets and steps repeat exactly (no "equal although similar"); the only advice is that the
    # observations are unbounded, which they are
    assert caught and all(any(u in str(w.message) for u in UNBOUNDED) for w in caught), [str(w.message) for w in caught]


def test_an_episode_ends_with_its_last_state_and_the_caller_resets():
    env = gymnasium.make("AnymalDArmStand-v0", overrides=["env.sim.episode_length_s=0.1"])
    inner = env.unwrapped.env
    obs, info = env.reset(seed=3)
    assert set(obs) == {"policy", "privileged"} and obs["policy"].dtype == np.float32 and info == {}
    hold = np.zeros(18, dtype=np.float32)
    for step in range(1, 6):  # 0.1 s = 5 control steps of 0.02 s
        obs, reward, terminated, truncated, info = env.step(hold)
        assert isinstance(reward, float) and terminated is False and truncated is (step == 5)
        assert info["reward_groups"].shape == (3,) and sum(info["reward_groups"]) == pytest.approx(reward, abs=1e-5)
    assert inner.episode_length.item() == 5  # not reset: the observation is of the state the episode ended in
    assert "termination/time_out" in info["log"]
    env.reset()
    assert inner.episode_length.item() == 0
    fall = gymnasium.make("AnymalDArmStand-v0", overrides=["env.terminations.min_base_height=10.0"])
    fall.reset(seed=0)
    _, _, terminated, truncated, info = fall.step(hold)
    assert terminated is True and truncated is False and info["log"]["termination/base_height"] == 1.0


def test_make_vec_stays_batched():
    venv = gymnasium.make_vec("AnymalDArmStand-v0", num_envs=3)
    assert isinstance(venv, LocoManipVectorEnv) and venv.action_space.shape == (3, 18)
    obs, _ = venv.reset(seed=0)
    assert obs["policy"].shape == (3, 155) and venv.observation_space.contains(obs)


def test_the_action_box_is_sigma_times_each_joints_clamp():
    """sigma_a = 2 and env.actions.clamp {arm: 0.5, HFE: 1.5}: the box is 2 x 0.5 = 1 on the six arm joints, 3 on each
    leg's HFE (indices 6 + 3 k + 1: 7, 10, 13, 16), 2 on the other leg joints; the vector env's box is the same per
    env."""
    overrides = ["env.actions.clamp={arm: 0.5, '.*_HFE': 1.5}", "env.actions.sigma=2.0"]
    env = gymnasium.make("AnymalDArmStand-v0", overrides=overrides)
    high = np.full(18, 2.0, dtype=np.float32)
    high[:6], high[[7, 10, 13, 16]] = 1.0, 3.0
    np.testing.assert_array_equal(env.action_space.high, high)
    np.testing.assert_array_equal(env.action_space.low, -high)
    venv = gymnasium.make_vec("AnymalDArmStand-v0", num_envs=2, overrides=overrides)
    np.testing.assert_array_equal(venv.action_space.high, np.stack([high, high]))
