"""Plot training curves of several runs from their TensorBoard logs (the paper's ablation figures).

    python scripts/plot_runs.py logs/anymal_d_arm_stand_cpu/*_ablation_* --out ablation.png \
        --tags metrics/ee_pos_error metrics/base_vel_error --max-iteration 200

One panel per tag, one line per run (labelled by the run folder's name after the timestamp), values
against the learning iteration, smoothed with a moving average of --smooth iterations. A resumed run's
repeated iterations keep their latest value. ``--max-iteration`` cuts every run there (compare a long run's
start with short ablation runs). ``--x wall`` plots against the run's training wall time instead (the
runner's ``Perf/training_wall_min``, what ``train.max_minutes`` counts; for older runs the minutes of collection
and update summed over the iterations, rsl-rl's ``Performance/*_time``), ``--max-minutes`` cuts there: comparisons at equal wall time (single vs multi
critic). It also prints, per run and tag, the mean of the last --smooth values.
"""

from __future__ import annotations

import argparse
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator  # noqa: E402

DEFAULT_TAGS = ("metrics/ee_pos_error", "metrics/base_vel_error")
TIME_TAGS = ("Performance/collection_time", "Performance/learning_time")
WALL_TAG = "Perf/training_wall_min"
LABELS = {"metrics/ee_pos_error": "EE position error [m]", "metrics/ee_orient_error": "EE orientation error [rad]",
          "metrics/base_vel_error": "base velocity error [m/s]"}


def load(run: str, tags) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    acc = EventAccumulator(run, size_guidance={"scalars": 0})
    acc.Reload()
    out = {}
    for tag in tags:
        if tag in acc.Tags()["scalars"]:
            latest = {e.step: e.value for e in sorted(acc.Scalars(tag), key=lambda e: e.wall_time)}
            steps = np.array(sorted(latest))
            out[tag] = (steps, np.array([latest[k] for k in steps]))
    return out


def wall_minutes(run: str) -> dict[int, float]:
    """Iteration -> training wall time [min] at its end: the runner's ``Perf/training_wall_min`` (what
    ``train.max_minutes`` counts: every sitting, start-up and saves included), else, for runs logged before it
    existed, the cumulative collection + update time."""
    logged = load(run, [WALL_TAG]).get(WALL_TAG)
    if logged is not None:
        return dict(zip(logged[0].tolist(), logged[1].tolist()))
    times = load(run, TIME_TAGS)
    if len(times) < len(TIME_TAGS):
        raise ValueError(f"{run} has no {' / '.join(TIME_TAGS)} logs: cannot plot against wall time")
    (steps, collect), (_, learn) = times[TIME_TAGS[0]], times[TIME_TAGS[1]]
    return dict(zip(steps.tolist(), (np.cumsum(collect + learn) / 60.0).tolist()))


def smooth(y: np.ndarray, k: int) -> np.ndarray:
    if k <= 1 or len(y) < k:
        return y
    return np.convolve(y, np.ones(k) / k, mode="valid")


def label(run: str) -> str:
    name = os.path.basename(os.path.normpath(run))
    return re.sub(r"^\d{4}-\d{2}-\d{2}_\d{2}-\d{2}-\d{2}_?", "", name) or name


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="run folders (with TensorBoard event files)")
    p.add_argument("--tags", nargs="+", default=list(DEFAULT_TAGS))
    p.add_argument("--out", default="runs.png")
    p.add_argument("--smooth", type=int, default=10)
    p.add_argument("--max-iteration", type=int, help="plot iterations <= this only")
    p.add_argument("--x", choices=["iteration", "wall"], default="iteration", help="the horizontal axis")
    p.add_argument("--max-minutes", type=float, help="plot training wall time <= this only (implies --x wall)")
    args = p.parse_args(argv)
    wall = args.x == "wall" or args.max_minutes is not None
    fig, axes = plt.subplots(1, len(args.tags), figsize=(6 * len(args.tags), 4), squeeze=False)
    for run in args.runs:
        data = load(run, args.tags)
        minutes = wall_minutes(run) if wall else None
        for ax, tag in zip(axes[0], args.tags):
            if tag in data:
                x, y = data[tag]
                keep = np.ones(len(x), dtype=bool)
                if args.max_iteration is not None:
                    keep &= x <= args.max_iteration
                if wall:
                    keep &= np.isin(x, list(minutes))
                    x = np.array([minutes.get(int(k), np.nan) for k in x])
                    if args.max_minutes is not None:
                        keep &= x <= args.max_minutes
                x, y = x[keep], y[keep]
                if not len(x):
                    continue
                ys = smooth(y, args.smooth)
                ax.plot(x[len(x) - len(ys):], ys, label=label(run))
                end = f"{x[-1]:.1f} min" if wall else f"{x[-1]}"
                print(f"{label(run):40s} {tag:28s} last {args.smooth} its (to {end}): {y[-args.smooth:].mean():.4f}")
    for ax, tag in zip(axes[0], args.tags):
        ax.set(xlabel="training wall time [min]" if wall else "iteration", ylabel=LABELS.get(tag, tag), title=tag)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
