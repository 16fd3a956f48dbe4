"""Make a trained run the shipped default of ``play.py``: a small checkpoint, its config and its exports.

    python scripts/ship_checkpoint.py logs/anymal_d_arm_stand_cpu/<run> checkpoints/anymal_d_arm_stand_cpu
    python scripts/ship_checkpoint.py logs/anymal_d_arm_stand_cpu/<run>/model_750.pt checkpoints/... --force

Writes ``DEST/model.pt`` (the given checkpoint, or the run's latest, without optimizer state: actor,
critics, normalisers, iteration, metadata), ``DEST/config.yaml`` (the resolved config of the sitting that
trained it: ``multicritic_ppo.runs.run_config``) and ``DEST/exports/policy.{onnx,pt}`` (checked against torch,
with the deployment card).

The new folder is built whole in a hidden folder beside DEST (``.<name>.shipping-*``) and then renamed into
place, so a failure leaves DEST as it was. A DEST that exists and is not empty is replaced only with
``--force``, and then kept beside it as ``DEST.replaced-<timestamp>``: the swap is two renames, and should the
second fail the old folder is renamed back, so DEST is always either the old or the new folder, whole.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def build(src: str, folder: str) -> dict:
    """Write the shipped files of checkpoint ``src`` into ``folder``; returns the checkpoint without optimizers."""
    import torch

    from cfg.files import atomic_path
    from evaluation import load
    from evaluation.modes import export
    from multicritic_ppo.runner import read_checkpoint
    from multicritic_ppo.runs import run_config

    small = {k: v for k, v in read_checkpoint(src).items() if "optimizer" not in k}
    with atomic_path(os.path.join(folder, "model.pt")) as tmp:
        torch.save(small, tmp)
    shutil.copy(run_config(os.path.dirname(src), src), os.path.join(folder, "config.yaml"))  # src's sitting's
    export(load(os.path.join(folder, "model.pt")), os.path.join(folder, "exports"), ["onnx", "jit"])
    return small


def swap_in(new: str, dest: str) -> str | None:
    """Rename the finished folder ``new`` to ``dest``; a ``dest`` with files is first renamed aside (returned),
    and renamed back if the second rename fails."""
    if not os.path.lexists(dest) or not os.listdir(dest):  # rename(2) replaces an empty folder
        os.rename(new, dest)
        return None
    from cfg.files import replaced_name

    old = replaced_name(dest)
    os.rename(dest, old)
    try:
        os.rename(new, dest)
    except BaseException:
        os.rename(old, dest)
        raise
    return old


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run", help="run folder (its latest checkpoint) or a model_<it>.pt in it")
    p.add_argument("dest", help="destination folder")
    p.add_argument("--force", action="store_true", help="replace an existing DEST (kept as DEST.replaced-<time>)")
    args = p.parse_args(argv)
    from cfg.files import umask
    from multicritic_ppo import completed_iterations
    from multicritic_ppo.runs import latest_checkpoint

    dest = os.path.normpath(args.dest)
    if os.path.lexists(dest) and not os.path.isdir(dest):
        sys.exit(f"error: {dest} exists and is not a folder")
    previous = sorted(os.listdir(dest)) if os.path.isdir(dest) else []
    if previous and not args.force:
        sys.exit(f"error: {dest} exists (with {', '.join(previous)}): pass --force to replace it (the old folder is "
                 f"kept beside it as {os.path.basename(dest)}.replaced-<timestamp>)")
    src = latest_checkpoint(args.run)
    parent = os.path.dirname(os.path.abspath(dest))
    os.makedirs(parent, exist_ok=True)
    staging = tempfile.mkdtemp(dir=parent, prefix=f".{os.path.basename(dest)}.shipping-")
    try:
        small = build(src, staging)
        os.chmod(staging, 0o777 & ~umask())  # mkdtemp makes it private; DEST gets what mkdir would give
        old = swap_in(staging, dest)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    print(f"shipped {src} (iteration {completed_iterations(small)}) to {dest}")
    if old is not None:
        left = sorted(set(previous) - set(os.listdir(dest)))
        print(f"the folder it replaced is kept as {old}" + (f" (only there: {', '.join(left)})" if left else ""))


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
