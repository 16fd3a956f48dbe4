"""``train.py``'s flags checked and turned into dotted settings (``evaluation.options`` is ``play.py``'s): a flag
sets one or more dotted settings (``FLAG_KEYS``), ``--distill`` the student's observation settings; a flag and a
dotted override of the same setting are an error; under torchrun each rank gets its env seed and device."""

from __future__ import annotations

import argparse
import os
import sys


FLAG_KEYS = {  # flag (its argparse dest): the dotted settings it sets to its value
    "num_envs": ("env.sim.num_envs",),
    "max_minutes": ("train.max_minutes",),
    "max_iterations": ("train.max_iterations",),
    "seed": ("train.seed", "env.sim.seed"),
    "device": ("train.device",),
    "init": ("train.init_checkpoint",),
    "backend": ("env.sim.backend",),
}
DISTILL_KEYS = ("env.observations.noise", "env.observations.clean_copy")  # --distill: the student sees noisy
# policy observations, the teacher a clean copy


def flag_settings(args: argparse.Namespace) -> dict[str, tuple[str, object]]:
    """{dotted setting: (the flag as given, the value it sets)} of the flags given."""
    out = {key: (f"--{flag} {getattr(args, flag)}", getattr(args, flag))
           for flag, keys in FLAG_KEYS.items() if getattr(args, flag) is not None for key in keys}
    if args.distill:
        out.update({key: ("--distill", "true") for key in DISTILL_KEYS})
    return out


def flag_overrides(args: argparse.Namespace) -> list[str]:
    return [f"{key}={value}" for key, (_, value) in flag_settings(args).items()]


def check_flags(args: argparse.Namespace) -> None:
    """Flags that would be ignored, or would silently drop a dotted override of the same setting: an error."""
    if args.distill and not args.teacher:
        sys.exit("--distill needs --teacher <run folder or checkpoint>")
    if args.teacher and not args.distill:
        sys.exit("--teacher is the teacher of --distill: add --distill to distil a student from it, or leave it out")
    flags = flag_settings(args)
    for override in args.overrides:
        key = override.split("=", 1)[0]
        # a shorthand names its setting without the section (env. / train.): cfg.registry.qualify
        for setting in (key, f"env.{key}", f"train.{key}"):
            if setting in flags:
                sys.exit(f"{flags[setting][0]} and the override {override} both set {setting}: give one of them")


def distributed_overrides(args) -> list[str]:
    """Under torchrun (WORLD_SIZE > 1): a different env seed per rank, and `--device cuda` -> cuda:LOCAL_RANK
    (rsl-rl's requirement). Single-process runs are unchanged."""
    world, rank = int(os.environ.get("WORLD_SIZE", "1")), int(os.environ.get("RANK", "0"))
    if world <= 1:
        return []
    out = [f"env.sim.seed={(args.seed or 0) + rank}"]
    if args.device in ("cuda", None):
        out.append(f"train.device=cuda:{int(os.environ.get('LOCAL_RANK', '0'))}")
    return out
