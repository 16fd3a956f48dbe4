"""Run a grid of training runs, one per combination of override values (reward-scaling sweeps, single vs
multi critic).

    python scripts/sweep.py --task anymal_d_arm rewards.loco.scale=1,5,10 algorithm.multi_critic=true,false \
        -- --num_envs 256 --max_iterations 500 --seed 1

An override whose value has top-level commas is a sweep axis (``key=v1,v2,...``); the others are passed to
every run unchanged (YAML lists ``[a, b]`` are values, not axes). Arguments after ``--`` go to ``train.py``
as they are. Each run gets its own folder ``logs/<task>/<timestamp>_<name>_<key>-<value>...``. The runs go
one after another; a failed run is reported and the sweep goes on. ``--dry-run`` prints the commands.
"""

from __future__ import annotations

import argparse
import itertools
import os
import re
import subprocess
import sys

TRAIN = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "train.py")


def split_values(value: str) -> list[str]:
    """Top-level comma split; brackets and braces protect their commas."""
    if value.strip().startswith(("[", "{")):
        return [value]
    return [v.strip() for v in value.split(",")]


def grid(overrides: list[str]) -> list[list[str]]:
    """The cartesian product of the sweep axes, each with the fixed overrides."""
    fixed, axes = [], []
    for text in overrides:
        if "=" not in text:
            raise SystemExit(f"override '{text}' is not key=value")
        key, value = text.split("=", 1)
        values = split_values(value)
        (axes.append([f"{key}={v}" for v in values]) if len(values) > 1 else fixed.append(text))
    return [fixed + list(combo) for combo in itertools.product(*axes)] if axes else [fixed]


def run_name(prefix: str, combo: list[str], axes_keys: set[str]) -> str:
    parts = [prefix] if prefix else []
    for text in combo:
        key, value = text.split("=", 1)
        if key in axes_keys:
            parts.append(f"{key.split('.')[-2] if key.endswith('.scale') else key.split('.')[-1]}-{value}")
    return re.sub(r"[^A-Za-z0-9_.-]", "_", "_".join(parts))


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    train_args = argv[argv.index("--") + 1:] if "--" in argv else []
    own = argv[: argv.index("--")] if "--" in argv else argv
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", required=True)
    p.add_argument("--name", default="sweep", help="prefix of the run names")
    p.add_argument("--dry-run", action="store_true")
    p.add_argument("overrides", nargs="*")
    args = p.parse_args(own)
    combos = grid(args.overrides)
    axes_keys = {o.split("=", 1)[0] for o in args.overrides if len(split_values(o.split("=", 1)[1])) > 1}
    failed = []
    for i, combo in enumerate(combos):
        cmd = [sys.executable, TRAIN, "--task", args.task, "--run_name", run_name(args.name, combo, axes_keys),
               *train_args, *combo]
        print(f"[{i + 1}/{len(combos)}] {' '.join(cmd)}", flush=True)
        if not args.dry_run and subprocess.call(cmd) != 0:
            failed.append(" ".join(combo))
    if failed:
        print(f"{len(failed)} of {len(combos)} runs failed:\n  " + "\n  ".join(failed))
    return 1 if failed else 0


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
