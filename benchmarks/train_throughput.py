"""End-to-end training throughput: environment steps per second, collection vs learning time
(docs/design.md, "Performance protocol").

For each N, the runner of ``train.py`` (multi-critic PPO, the task's networks, 24 steps per env) runs
--iterations iterations per thread setting; the settings are interleaved --repeats times and the medians
reported. The thread settings compare torch's thread count while collecting (the env's small tensors)
and while learning; MuJoCo always uses every CPU.

    python benchmarks/train_throughput.py --task anymal_d_arm --num-envs 256 1024
    python benchmarks/train_throughput.py --compare                      # PREVIOUS vs NEW, per task
    python benchmarks/train_throughput.py --compare --tasks anymal_d_arm --new train.algorithm.num_mini_batches=2

``--compare`` builds, per task (default anymal_d_arm and anymal_d_arm_stand_cpu, N = 512), one runner with
the settings the task's previous shipped recipe trained with ("previous": the task's config + ``PREVIOUS``:
the paper's 400 Hz x 8 Newton physics, 8 epochs; for the stand task its version 7) and one with the
``--new`` overrides added (default ``NEW``, per task: the full task's CPU recipe settings, the stand task's
own defaults, its version 9), runs
them interleaved --repeats times (--iterations each, collect and learn on every CPU) in this one process,
and prints the medians and, last, one line ``speedup: <ratio>x (<task>)`` per task (env steps per second,
new / previous); each runner uses its own config's torch thread settings.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import torch  # noqa: E402

import envs  # noqa: E402
from envs.tasks import load_task  # noqa: E402
from multicritic_ppo import Runner, to_rsl_rl  # noqa: E402

SETTINGS = {"collect 1 / learn all": (1, 0), "collect all / learn all": (0, 0)}
# the candidate CPU settings (docs/results/training_speed.md; the stand recipe's v9 took its physics and
# critics of [64, 64] with 6 epochs): 200 Hz x 4 PGS 10 physics, actor [256, 128], critics [128, 128], 5 epochs
CPU_PHYSICS = ["env.sim.timestep=0.005", "env.sim.decimation=4", "env.sim.solver=pgs", "env.sim.iterations=10"]
CPU_PHYSICS_NEWTON = ["env.sim.timestep=0.005", "env.sim.decimation=4", "env.sim.solver=newton",
                      "env.sim.iterations=null", "env.sim.tolerance=1.0e-5"]  # the same rate, Newton to tolerance 1e-5
CPU_UPDATE = ["train.actor.hidden_dims=[256, 128]", "train.critic.hidden_dims=[128, 128]",
              "train.algorithm.num_learning_epochs=5"]
CPU_SETTINGS = CPU_PHYSICS + CPU_UPDATE
# the physics and update the full task's CPU recipe trains with (cfg/anymal_d_arm_cpu.yaml, the shipped v7:
# the physics part of the candidate, CPU-sized [256, 128] networks, 8 epochs), as overrides of anymal_d_arm
CPU_RECIPE = [*CPU_PHYSICS, "train.actor.hidden_dims=[256, 128]", "train.critic.hidden_dims=[256, 128]",
              "train.algorithm.num_learning_epochs=8"]
# --compare's "new" per task: anymal_d_arm as its CPU recipe trains it; the stand task as its recipe (version
# 9: 200 Hz x 4 PGS 10, critics [64, 64], 6 epochs; checkpoints/anymal_d_arm_stand_cpu) trains it
NEW = {"anymal_d_arm": CPU_RECIPE, "anymal_d_arm_stand_cpu": []}
# the settings the tasks' previous shipped or documented runs trained with, as overrides of the task configs:
# anymal_d_arm's own defaults (the paper's), and the stand recipe's version 7 (checkpoints/anymal_d_arm_stand_cpu_v7:
# the paper's physics, [256, 128] critics, 8 epochs, and its learning settings)
PAPER_PHYSICS = ["env.sim.timestep=null", "env.sim.decimation=8", "env.sim.solver=null", "env.sim.iterations=null",
                 "env.sim.tolerance=null"]
PREVIOUS = {
    "anymal_d_arm": [*PAPER_PHYSICS, "train.actor.hidden_dims=[512, 256, 128]",
                     "train.critic.hidden_dims=[512, 256, 128]", "train.algorithm.num_learning_epochs=8"],
    "anymal_d_arm_stand_cpu": [*PAPER_PHYSICS, "train.actor.hidden_dims=[256, 128]",
                               "train.critic.hidden_dims=[256, 128]", "train.algorithm.num_learning_epochs=8",
                               "train.algorithm.init_noise_std=0.5", "train.algorithm.group_weights={}",
                               "env.curriculum.min_base_height_iterations=[500, 850]",
                               "env.rewards.mani.terms.ee_orient_exp={weight: 4.0, params: {s: 0.01}}",
                               "train.max_iterations=651"],
}


def measure(runner: Runner, iterations: int, collect_threads: int, learn_threads: int) -> tuple[float, float]:
    """Seconds per iteration spent collecting and learning (means over ``iterations``), as rsl-rl's learn()
    times them and hands them to its logger."""
    runner.cfg["collect_torch_threads"], runner.cfg["torch_threads"] = collect_threads, learn_threads
    times = {"collect": 0.0, "learn": 0.0}
    log = runner.logger.log

    def timed_log(**kw):
        times["collect"] += kw["collect_time"]
        times["learn"] += kw["learn_time"]
        return log(**kw)

    runner.logger.log = timed_log
    try:
        runner.learn(iterations)
    finally:
        runner.logger.log = log
    return times["collect"] / iterations, times["learn"] / iterations


def make_runner(task: str, n: int, overrides) -> tuple[Runner, int]:
    cfg = load_task(task, [f"env.sim.num_envs={n}", *overrides])
    runner = Runner(envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env)), to_rsl_rl(cfg.train), log_dir=None, meta={"task": task})
    return runner, n * cfg.train.num_steps_per_env


def compare(args) -> None:
    """Previous defaults vs the current ones (+ --new), interleaved, per task; a speed-up line per task, last."""
    unknown = [t for t in args.tasks if t not in PREVIOUS]
    if unknown:
        raise SystemExit(f"error: no previous defaults recorded for {unknown}; --compare knows {sorted(PREVIOUS)}")
    print(f"# {os.cpu_count()} CPUs, N = {args.num_envs[0]}, {args.iterations} iterations x {args.repeats} "
          "interleaved repeats, medians")
    print(f"{'task':>24} {'setting':>9} {'collect [s]':>12} {'learn [s]':>10} {'env steps/s':>12}")
    speedups = {}
    for task in args.tasks:
        new = NEW[task] if args.new is None else args.new
        print(f"# {task}: previous = defaults + {' '.join(PREVIOUS[task])}; "
              f"new = defaults + {' '.join(new) or '(nothing)'}")
        runners = {name: make_runner(task, args.num_envs[0], o) for name, o in (("previous", PREVIOUS[task]),
                                                                                ("new", new))}
        results = {name: [] for name in runners}
        threads = {name: (r.cfg["collect_torch_threads"], r.cfg["torch_threads"]) for name, (r, _) in runners.items()}
        for name, (runner, _) in runners.items():
            measure(runner, 1, *threads[name])  # warm-up
        for _ in range(args.repeats):
            for name, (runner, _) in runners.items():  # each with its own config's thread settings
                results[name].append(measure(runner, args.iterations, *threads[name]))
        rate = {}
        for name, rs in results.items():
            collect, learn = statistics.median(r[0] for r in rs), statistics.median(r[1] for r in rs)
            rate[name] = runners[name][1] / (collect + learn)
            print(f"{task:>24} {name:>9} {collect:>12.2f} {learn:>10.2f} {rate[name]:>12.0f}", flush=True)
        speedups[task] = rate["new"] / rate["previous"]
    for task, ratio in speedups.items():
        print(f"speedup: {ratio:.2f}x ({task})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="anymal_d_arm")
    parser.add_argument("--num-envs", type=int, nargs="+", help="default: 256 1024 (--compare: 512)")
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--compare", action="store_true", help="previous defaults vs --new, per --tasks")
    parser.add_argument("--tasks", nargs="+", default=["anymal_d_arm", "anymal_d_arm_stand_cpu"])
    parser.add_argument("--new", nargs="*", default=None,
                        help="--compare: the overrides of the new settings, for every task (default: NEW, per task)")
    args = parser.parse_args()
    args.num_envs = args.num_envs or ([512] if args.compare else [256, 1024])
    if args.compare:
        return compare(args)
    print(f"# task {args.task}, {os.cpu_count()} CPUs, {args.iterations} iterations x {args.repeats} repeats, medians")
    print(f"{'N':>6} {'setting':>24} {'collect [s]':>12} {'learn [s]':>10} {'env steps/s':>12}")
    for n in args.num_envs:
        runner, steps = make_runner(args.task, n, [])
        results = {name: [] for name in SETTINGS}
        measure(runner, 1, 1, 0)  # warm-up
        for _ in range(args.repeats):
            for name, (c, learn) in SETTINGS.items():
                results[name].append(measure(runner, args.iterations, c, learn))
        for name, rs in results.items():
            collect = statistics.median(r[0] for r in rs)
            learn = statistics.median(r[1] for r in rs)
            print(f"{n:>6} {name:>24} {collect:>12.2f} {learn:>10.2f} {steps / (collect + learn):>12.0f}", flush=True)
    torch.set_num_threads(os.cpu_count() or 1)


if __name__ == "__main__":
    main()
