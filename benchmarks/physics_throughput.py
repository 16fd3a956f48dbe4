"""Raw physics throughput of the CPU MuJoCo backend: robot-substeps per second (the physical limit).

Each measurement resets N robots to the standing pose, then steps 8 substeps per control step with new
random joint targets (default pose +- 0.15 rad) every control step, no MDP work. Reported: the median
over --repeats runs of --steps control steps, for each N and thread count, and the 2-thread speed-up.

    python benchmarks/physics_throughput.py                 # N in {64, 256, 1024}, 1 and 2 threads
    python benchmarks/physics_throughput.py --num-envs 256 --threads 2
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import mujoco  # noqa: E402
import torch  # noqa: E402

import robots  # noqa: E402
from envs.physics import MujocoCpuBackend  # noqa: E402

R = robots.ANYMAL_D_ARM


def standing(model: mujoco.MjModel, n: int) -> tuple[torch.Tensor, torch.Tensor]:
    qpos = torch.zeros(n, model.nq, dtype=torch.float64)
    qpos[:, 2], qpos[:, 3] = R.spawn_base_height, 1.0
    qpos[:, 7:] = torch.tensor(R.default_joint_pos, dtype=torch.float64)
    return qpos, torch.zeros(n, model.nv, dtype=torch.float64)


def measure(backend: MujocoCpuBackend, steps: int, substeps: int, seed: int) -> float:
    """Robot-substeps per second over ``steps`` control steps from the standing pose."""
    n = backend.num_envs
    backend.reset(torch.arange(n), *standing(backend.model, n))
    g = torch.Generator().manual_seed(seed)
    default = torch.tensor(R.default_joint_pos)
    targets = [default + 0.3 * (torch.rand(n, 18, generator=g) - 0.5) for _ in range(steps)]
    start = time.perf_counter()
    for t in targets:
        backend.step(t, substeps)
    return n * steps * substeps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--num-envs", type=int, nargs="+", default=[64, 256, 1024])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--steps", type=int, default=25, help="control steps per run")
    parser.add_argument("--substeps", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    model = mujoco.MjModel.from_xml_path(R.xml_path)
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, mujoco {mujoco.__version__}")
    print(f"# {args.steps} control steps x {args.substeps} substeps per run, median of {args.repeats} runs")
    print(f"{'N':>6} {'threads':>7} {'substeps/s':>12} {'ctrl steps/s':>13} {'speed-up':>9}")
    for n in args.num_envs:
        base = None
        for nthread in args.threads:
            backend = MujocoCpuBackend(model, n, nthread=nthread)
            measure(backend, 2, args.substeps, seed=0)  # warm-up
            rate = statistics.median(measure(backend, args.steps, args.substeps, seed=r) for r in range(args.repeats))
            base = base or rate
            print(f"{n:>6} {nthread:>7} {rate:>12.0f} {rate / args.substeps:>13.0f} {rate / base:>8.2f}x", flush=True)


if __name__ == "__main__":
    main()
