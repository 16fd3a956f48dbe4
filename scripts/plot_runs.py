"""Plot training curves of several runs from their TensorBoard logs (the paper's ablation figures).

    python scripts/plot_runs.py logs/anymal_d_arm_stand_cpu/*_ablation_* --out ablation.png \
        --tags metrics/ee_pos_error metrics/base_vel_error --max-iteration 200

One panel per tag, one line per run (labelled by the run folder's name after the timestamp), values
against the learning iteration, smoothed with a moving average of --smooth iterations. A resumed run's
repeated iterations keep their latest value. ``--max-iteration`` cuts every run there (compare a long run's
start with short ablation runs). It also prints, per run and tag, the mean of the last --smooth values.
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
    args = p.parse_args(argv)
    fig, axes = plt.subplots(1, len(args.tags), figsize=(6 * len(args.tags), 4), squeeze=False)
    for run in args.runs:
        data = load(run, args.tags)
        for ax, tag in zip(axes[0], args.tags):
            if tag in data:
                x, y = data[tag]
                if args.max_iteration is not None:
                    x, y = x[x <= args.max_iteration], y[x <= args.max_iteration]
                ys = smooth(y, args.smooth)
                ax.plot(x[len(x) - len(ys):], ys, label=label(run))
                print(f"{label(run):40s} {tag:28s} last {args.smooth} its (to {x[-1]}): {y[-args.smooth:].mean():.4f}")
    for ax, tag in zip(axes[0], args.tags):
        ax.set(xlabel="iteration", ylabel=LABELS.get(tag, tag), title=tag)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
