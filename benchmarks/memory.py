"""Resident memory over a long training run (docs/design.md, "Performance protocol"): is it flat?

Trains ``--task`` with the runner of ``train.py`` for ``--minutes`` of wall time and samples the process's
resident set size (RSS, /proc/self/status) after every iteration. Prints the RSS after the first
``--warmup`` iterations (allocator and caches settled), the last value, the maximum and the drift
(last / warm-up - 1); the target is |drift| < 5 %. ``--csv`` writes every sample.

    python benchmarks/memory.py --task anymal_d_arm_stand --num-envs 256 --minutes 30
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import envs  # noqa: E402
from envs.tasks import load_task  # noqa: E402
from multicritic_ppo import Runner, to_rsl_rl  # noqa: E402


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="anymal_d_arm_stand")
    parser.add_argument("--num-envs", type=int, default=256)
    parser.add_argument("--minutes", type=float, default=30.0)
    parser.add_argument("--warmup", type=int, default=5, help="iterations before the reference sample")
    parser.add_argument("--csv", help="write (seconds, iteration, rss MB) samples here")
    args = parser.parse_args()
    cfg = load_task(args.task, [f"env.sim.num_envs={args.num_envs}"])
    runner = Runner(envs.make(args.task, num_envs=args.num_envs), to_rsl_rl(cfg.train), log_dir=None,
                    meta={"task": args.task})
    samples, start = [], time.time()
    while time.time() - start < args.minutes * 60:
        runner.learn(1)
        samples.append((time.time() - start, runner.current_learning_iteration, rss_mb()))
        if len(samples) % 50 == 0:
            print(f"  {samples[-1][0] / 60:5.1f} min, iteration {samples[-1][1]}, RSS {samples[-1][2]:.0f} MB", flush=True)
    ref = samples[min(args.warmup, len(samples) - 1)][2]
    last, peak = samples[-1][2], max(s[2] for s in samples)
    print(f"# {args.task}, N={args.num_envs}, {samples[-1][1]} iterations in {samples[-1][0] / 60:.1f} min")
    print(f"RSS after {args.warmup} iterations {ref:.0f} MB, last {last:.0f} MB, max {peak:.0f} MB, "
          f"drift {100 * (last / ref - 1):+.2f} %")
    if args.csv:
        with open(args.csv, "w") as f:
            f.write("seconds,iteration,rss_mb\n")
            f.writelines(f"{t:.1f},{it},{m:.1f}\n" for t, it, m in samples)


if __name__ == "__main__":
    main()
