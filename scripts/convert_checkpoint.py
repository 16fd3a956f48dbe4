"""Convert a checkpoint that the tools refuse to read as data (it holds Python objects, e.g. numpy scalars of an
older version) into one of tensors and plain data only, once. Unpickling the old file can run code: convert only
files you trust (your own runs), and say so with ``--trust``.

    python scripts/convert_checkpoint.py logs/anymal_d_arm_cpu/<run>/model_500.pt --trust
    python scripts/convert_checkpoint.py logs/anymal_d_arm_cpu/<run> --trust      # every model_<it>.pt in it

Each converted file is rewritten atomically in place; the original is kept beside it as ``<file>.orig``. A file
that already reads as data is left alone. numpy arrays become tensors, numpy scalars Python numbers; anything
else that is not a tensor, number, string, bool, None or a list / tuple / dict of those is an error naming it.
"""

from __future__ import annotations

import argparse
import glob
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def plain(value, where: str = "checkpoint"):
    """``value`` with numpy arrays as tensors and numpy scalars as Python numbers; a TypeError names an object
    that has no plain form."""
    import numpy as np
    import torch

    if isinstance(value, np.generic):  # before the Python types: np.float64 is a float subclass
        return value.item()
    if isinstance(value, np.ndarray):
        return torch.from_numpy(value.copy())
    if isinstance(value, torch.Tensor) or value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, dict):
        return {k: plain(v, f"{where}[{k!r}]") for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(plain(v, f"{where}[{i}]") for i, v in enumerate(value))
    raise TypeError(f"{where} is a {type(value).__module__}.{type(value).__name__}, which has no plain form")


def convert(path: str) -> bool:
    """Rewrite ``path`` as plain data (True), or leave a file that already reads as data alone (False)."""
    import torch

    from cfg.files import atomic_path
    from multicritic_ppo.runner import CheckpointMismatch, read_checkpoint

    try:
        read_checkpoint(path)
        return False
    except CheckpointMismatch as err:
        if "holds a Python object" not in str(err):
            raise
    loaded = plain(torch.load(path, weights_only=False, map_location="cpu"))  # trusted by --trust
    shutil.copy2(path, path + ".orig")
    with atomic_path(path) as tmp:
        torch.save(loaded, tmp)
    read_checkpoint(path)  # it reads as data now
    return True


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("target", help="a model_<it>.pt, or a run folder (every model_<it>.pt in it)")
    p.add_argument("--trust", action="store_true", help="the files are yours: unpickling them may run their code")
    args = p.parse_args(argv)
    files = sorted(glob.glob(os.path.join(args.target, "model_*.pt"))) if os.path.isdir(args.target) else [args.target]
    if not files or not all(os.path.isfile(f) for f in files):
        sys.exit(f"error: {args.target}: no checkpoint file (a model_<it>.pt, or a run folder holding some)")
    if not args.trust:
        sys.exit("error: converting unpickles the old file, which can run code it holds: pass --trust for your own "
                 "files only")
    for f in files:
        try:
            print(f"{f}: {'converted (the original kept as ' + f + '.orig)' if convert(f) else 'already data'}")
        except Exception as err:  # noqa: BLE001 -- one line per file that cannot be converted
            sys.exit(f"error: {f}: {err}")


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
