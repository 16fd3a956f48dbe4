"""Make a trained run the shipped default of ``play.py``: a small checkpoint, its config and its exports.

    python scripts/ship_checkpoint.py logs/anymal_d_arm_stand_cpu/<run> checkpoints/anymal_d_arm_stand_cpu
    python scripts/ship_checkpoint.py logs/anymal_d_arm_stand_cpu/<run>/model_750.pt checkpoints/...

Writes ``DEST/model.pt`` (the given checkpoint, or the run's latest, without optimizer state: actor,
critics, normalisers, iteration, metadata), ``DEST/config.yaml`` (the resolved config of the sitting that
trained it: ``multicritic_ppo.runs.run_config``) and ``DEST/exports/policy.{onnx,pt}`` (checked against torch,
with the deployment card).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import torch  # noqa: E402


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run", help="run folder (its latest checkpoint) or a model_<it>.pt in it")
    p.add_argument("dest", help="destination folder")
    args = p.parse_args(argv)
    from multicritic_ppo.runs import latest_checkpoint, run_config

    src = latest_checkpoint(args.run)
    run_dir = os.path.dirname(src)
    os.makedirs(args.dest, exist_ok=True)
    loaded = torch.load(src, weights_only=False, map_location="cpu")
    small = {k: v for k, v in loaded.items() if "optimizer" not in k}
    tmp = os.path.join(args.dest, "model.pt.tmp")
    torch.save(small, tmp)
    os.replace(tmp, os.path.join(args.dest, "model.pt"))
    shutil.copy(run_config(run_dir, src), os.path.join(args.dest, "config.yaml"))  # the config of src's sitting
    from evaluation import load
    from evaluation.modes import export
    from multicritic_ppo import completed_iterations

    export(load(os.path.join(args.dest, "model.pt")), os.path.join(args.dest, "exports"), ["onnx", "jit"])
    print(f"shipped {src} (iteration {completed_iterations(loaded)}) to {args.dest}")


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
