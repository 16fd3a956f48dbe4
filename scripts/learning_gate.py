"""A learning gate on a controlled run, several seeds per setting: does a settings change make the
policy learn worse per env step?

Each run is the learning test's (tests/multicritic_ppo/test_learning.py): the fixed-base arm task, 256 envs x
24 steps x --iterations, then the deterministic policy on a separately seeded env (128 envs, 3 s from reset):
the mean distance from the EE to the commanded waypoints before and after. One run per (setting, seed), the
seed setting both torch's generator (network initialisation, action noise) and the env's
(``env.sim.seed``: commands, randomization). Prints a row per run and, last, per setting the mean and
standard deviation over seeds of the distance after training and of its change in % -- a single run is
one draw of a chaotic process, so compare settings only by these spreads.

    python scripts/learning_gate.py                                  # every setting in SETTINGS, seeds 1 2 3
    python scripts/learning_gate.py --settings defaults physics_pgs --seeds 1 2 3 4
    python scripts/learning_gate.py --settings defaults --seeds 0 1 2 --recipe-arm   # the learning test's run

``--recipe-arm`` sets the task up as the CPU recipes' first stage does (RECIPE_ARM): arm actions offset from
the default pose by up to 1 rad (the paper's offsets from the current joints make an arm action a torque and
the exploration noise a random walk of the joints, docs/experiments/walk_reach_recipe.md), goals within 0.5 m
of the EE, and the coarse EE position kernel Phi(e, 0.25) beside the paper's Phi(e, 0.005), which is ~0 at
the untrained arm's 0.4-0.6 m. Without it whether a seed learns in 80 iterations is a draw
(docs/results/training_speed.md, "The learning gate").
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import torch  # noqa: E402

import envs  # noqa: E402
from envs.tasks import load_task  # noqa: E402
from multicritic_ppo import Runner, to_rsl_rl  # noqa: E402

from benchmarks.train_throughput import CPU_PHYSICS as PHYSICS_PGS  # noqa: E402
from benchmarks.train_throughput import CPU_PHYSICS_NEWTON as PHYSICS_NEWTON  # noqa: E402
from benchmarks.train_throughput import CPU_UPDATE as UPDATE  # noqa: E402

SETTINGS = {
    "defaults": [],  # the paper's 400 Hz x 8 Newton
    "physics_pgs": PHYSICS_PGS,  # 200 Hz x 4, PGS 10 iterations
    "physics_newton": PHYSICS_NEWTON,  # 200 Hz x 4, Newton, tolerance 1e-5
    "update": UPDATE,  # [128, 128] critics, 5 epochs
    "pgs_update": PHYSICS_PGS + UPDATE,  # the first candidate CPU settings
    "newton_update": PHYSICS_NEWTON + UPDATE,
}
RECIPE_ARM = ["env.actions.arm_reference=default", "env.actions.arm_scale=1.0",
              "env.commands.ee.max_goal_distance=0.5",
              "env.rewards.mani.terms.ee_pos_coarse={func: ee_pos_exp, weight: 2.0, params: {s: 0.25}}"]


def waypoint_distance(runner: Runner, env, steps: int = 150) -> float:
    """Mean EE-to-waypoint distance [m] of the deterministic policy over ``steps`` from a seeded reset."""
    policy = runner.alg.get_policy()
    env.seed(123)
    obs = env.reset()
    total = 0.0
    with torch.inference_mode():
        for _ in range(steps):
            waypoint = env.commands.ee.waypoint_pos.clone()
            obs, *_ = env.step(policy(obs))
            total += (env.robot.ee_pos_t - waypoint).norm(dim=-1).mean().item()
    return total / steps


def run(overrides: list[str], seed: int, iterations: int) -> tuple[float, float, float]:
    """(distance before, distance after [m], training wall time [s]) of one seeded run of anymal_d_arm_fixed
    with ``overrides`` (its training and its evaluation env)."""
    torch.manual_seed(seed)
    cfg = load_task("anymal_d_arm_fixed", ["env.sim.num_envs=256", f"env.sim.seed={seed}", *overrides])
    train_env = envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env))
    eval_cfg = load_task("anymal_d_arm_fixed", ["env.sim.num_envs=128", "env.sim.seed=123", *overrides])
    eval_env = envs.LocoManipEnv(eval_cfg.env)
    runner = Runner(train_env, to_rsl_rl(cfg.train), log_dir=None, meta={"task": "anymal_d_arm_fixed"})
    before = waypoint_distance(runner, eval_env)
    start = time.perf_counter()
    runner.learn(iterations)
    wall = time.perf_counter() - start
    return before, waypoint_distance(runner, eval_env), wall


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--iterations", type=int, default=80)
    parser.add_argument("--recipe-arm", action="store_true", help="the CPU recipes' arm actions, near goals and "
                        "coarse kernel (RECIPE_ARM)")
    args = parser.parse_args(argv)
    task = RECIPE_ARM if args.recipe_arm else []
    print(f"# anymal_d_arm_fixed{' ' + ' '.join(task) if task else ''}, 256 envs x 24 steps x {args.iterations} "
          f"iterations, {os.cpu_count()} CPUs")
    print(f"{'setting':>16} {'seed':>5} {'before [m]':>11} {'after [m]':>10} {'change':>8} {'train [s]':>10}")
    results = {name: [] for name in args.settings}
    for seed in args.seeds:  # settings interleaved, so machine noise spreads over all of them
        for name in args.settings:
            before, after, wall = run(task + SETTINGS[name], seed, args.iterations)
            results[name].append((after, 100.0 * (after / before - 1.0), wall))
            print(f"{name:>16} {seed:>5} {before:>11.3f} {after:>10.3f} {results[name][-1][1]:>7.1f}% {wall:>10.0f}",
                  flush=True)
    print(f"# over seeds {args.seeds}: mean +- std")
    for name, rs in results.items():
        after, change, wall = zip(*rs)
        spread = (lambda xs: statistics.stdev(xs) if len(xs) > 1 else 0.0)
        print(f"{name:>16}: after {statistics.mean(after):.3f} +- {spread(after):.3f} m, change "
              f"{statistics.mean(change):+.1f} +- {spread(change):.1f} %, train {statistics.mean(wall):.0f} s")


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
