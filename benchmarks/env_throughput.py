"""Full environment step vs raw physics, side by side in one run (docs/design.md, "Performance protocol").

For each N: one env of the task, --steps full ``env.step`` calls (all MDP work: commands, observations,
rewards, randomization, terrain, resets), with the time spent inside the physics backend's ``step``
(8 substeps, the very same states) measured inside the same calls. Physics-only throughput is
N * steps / physics time, the env's is N * steps / total time; their ratio (the target is >= 0.8) is the
fraction of the env step spent in physics. Medians over --repeats runs. Actions are N(0, 0.3^2): an
untrained policy, so robots fall and reset as early in training.

    python benchmarks/env_throughput.py --task anymal_d_arm --num-envs 256 1024
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import torch  # noqa: E402

from envs.tasks import load_task  # noqa: E402
from envs.env import LocoManipEnv  # noqa: E402
from envs.physics import default_num_threads  # noqa: E402


class PhysicsTimer:
    """Wraps ``backend.step`` and accumulates the seconds spent in it."""

    def __init__(self, backend) -> None:
        self.seconds, self._step = 0.0, backend.step
        backend.step = self

    def __call__(self, *args, **kwargs):
        start = time.perf_counter()
        out = self._step(*args, **kwargs)
        self.seconds += time.perf_counter() - start
        return out


def run(env: LocoManipEnv, timer: PhysicsTimer, steps: int, gen: torch.Generator) -> tuple[float, float]:
    """(env steps/s, physics-only steps/s) over ``steps`` env steps."""
    actions = [0.3 * torch.randn(env.num_envs, env.num_actions, generator=gen) for _ in range(steps)]
    timer.seconds = 0.0
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    total = time.perf_counter() - start
    return env.num_envs * steps / total, env.num_envs * steps / timer.seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="anymal_d_arm")
    parser.add_argument("--num-envs", type=int, nargs="+", default=[256, 1024])
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=0, help="MuJoCo threads (0: all CPUs)")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch threads of the env (train.py: 1)")
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    threads = args.threads or default_num_threads()
    print(f"# task {args.task}, {threads} MuJoCo threads, torch threads {torch.get_num_threads()}, "
          f"{args.steps} steps x {args.repeats} alternations, medians")
    print(f"{'N':>6} {'env steps/s':>12} {'physics steps/s':>16} {'env/physics':>12}")
    for n in args.num_envs:
        cfg = load_task(args.task, [f"env.sim.num_envs={n}", f"env.sim.nthread={threads}"]).env
        env = LocoManipEnv(cfg)
        env.reset()
        timer, gen = PhysicsTimer(env.backend), torch.Generator().manual_seed(0)
        run(env, timer, 3, gen)  # warm-up
        rates = [run(env, timer, args.steps, gen) for _ in range(args.repeats)]
        e = statistics.median(r[0] for r in rates)
        p = statistics.median(r[1] for r in rates)
        ratio = statistics.median(r[0] / r[1] for r in rates)
        print(f"{n:>6} {e:>12.0f} {p:>16.0f} {ratio:>11.2f}x", flush=True)


if __name__ == "__main__":
    main()
