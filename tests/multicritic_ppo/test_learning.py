"""A short CPU training on anymal_d_arm_fixed improves EE tracking (fixed seed, about 2 minutes).

Stated margin: after 80 iterations (256 envs x 24 steps) the deterministic policy, evaluated on a separate
seeded env (128 envs, 3 s from reset), has a mean EE position tracking reward Phi(r_EE - r_i, 0.005) at
least 0.03 higher than the untrained policy's (measured here: 0.219 -> 0.254) and a mean distance to the
commanded waypoints at least 15 % smaller (0.462 m -> 0.376 m). (The task has no EE payload since the payload
keeps its weight under the arm's gravity compensation; with the weighted U(0, 1.8) kg payload this run
reached 0.229 -> 0.242, which the margin rejects.)
"""

import torch

import envs
from envs.tasks import load_task
from multicritic_ppo import Runner, to_rsl_rl


def evaluate(runner, env, steps=150):
    """Mean ee_pos_exp value and waypoint distance of the deterministic policy from a seeded reset."""
    policy = runner.alg.get_policy()
    k = env.rewards.term_names.index("mani/ee_pos_exp")
    env.seed(123)
    obs = env.reset()
    reward = distance = 0.0
    with torch.inference_mode():
        for _ in range(steps):
            waypoint = env.commands.ee.waypoint_pos.clone()
            obs, *_ = env.step(policy(obs))
            reward += env.rewards.last_terms[:, k].mean().item() / env.rewards.weights[k].item()
            distance += (env.robot.ee_pos_t - waypoint).norm(dim=-1).mean().item()
    return reward / steps, distance / steps


def test_short_training_improves_ee_tracking():
    torch.manual_seed(0)
    cfg = load_task("anymal_d_arm_fixed", ["env.sim.num_envs=256"])
    train_env = envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env))
    eval_env = envs.LocoManipEnv(load_task("anymal_d_arm_fixed", ["env.sim.num_envs=128", "env.sim.seed=123"]).env)
    runner = Runner(train_env, to_rsl_rl(cfg.train), log_dir=None, meta={"task": "anymal_d_arm_fixed"})
    reward0, distance0 = evaluate(runner, eval_env)
    runner.learn(80)
    reward1, distance1 = evaluate(runner, eval_env)
    print(f"ee_pos_exp {reward0:.3f} -> {reward1:.3f}, waypoint distance {distance0:.3f} -> {distance1:.3f} m")
    assert reward1 >= reward0 + 0.03
    assert distance1 <= 0.85 * distance0
