"""Train a policy: multi-critic PPO (or the single-critic ablation), or distil a student
(docs/design.md, "Run folders and checkpoints").

    python train.py --task anymal_d_arm_stand --num_envs 64 --max_iterations 5
    python train.py --task anymal_d_arm rewards.loco.scale=5 algorithm.multi_critic=false
    python train.py --task anymal_d_arm --resume logs/anymal_d_arm/2026-12-13_10-00-00_baseline
    python train.py --task anymal_d_arm --init checkpoints/anymal_d_arm_stand_cpu/model.pt
    python train.py --task anymal_d_arm --distill --teacher logs/anymal_d_arm/<run>
    python train.py --task anymal_d_arm --print-config

Overrides are dotted paths into the task file, with YAML-parsed values; ``env.`` / ``train.`` may be left
out when the key is unambiguous. Runs go to ``logs/<task>/<timestamp>[_<run_name>]/`` with the resolved
``config.yaml``, TensorBoard events, checkpoints ``model_<it>.pt`` and ``exports/policy.{onnx,pt}``.
``--max_iterations`` is the number of iterations of this invocation, ``--max_minutes`` the run's training wall
time over all its sittings (whichever ends first; checkpoints carry the time spent); a resumed run continues its
iteration count, optimizer and normaliser state in its own folder; ``--init`` (``train.init_checkpoint``) starts
a new run from another run's actor and critics (a staged curriculum). Every invocation, resumed or not, starts
its fresh envs at random points of their episodes (rsl-rl's ``init_at_random_ep_len``): with all envs at step 0
every episode a resumed run logged for its first 20 s of simulated time ended in a fall (metrics/terminated
1.0), and all its envs timed out together.

A flag and a dotted override of the same setting (``--num_envs 8 env.sim.num_envs=16``, ``--seed`` and
``train.seed``, ...) are an error, as is ``--teacher`` without ``--distill``. A run folder has one writer: while
training, the folder holds ``.writer.lock`` (pid and host); a second ``train.py`` on it (``--resume``) is refused,
naming that process, and the lock of a process that died is taken over with a warning.

Exit status:
    0    done: the iterations (or the wall-time budget) trained, the last checkpoint and the exports written
    2    error (bad flag, override, task file, checkpoint, device, a locked run folder, ...): one line
         ``error: ...``; a failed start writes no run folder, a failed resume leaves its folder as it was
    75   stopped by SIGTERM or SIGINT during training: the last completed iteration saved, the exports written;
         ``--resume`` goes on (``EXIT_STOPPED``, sysexits' EX_TEMPFAIL)
    128+N  stopped at once by signal N (130 SIGINT, 143 SIGTERM): a second signal, or one outside the training
         iterations (set-up, a stage's rebuild, the export); every file written before is whole, no temporary
         file is left, the lock is released; ``--resume`` goes on from the last checkpoint
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal

import numpy as np
import torch

from cfg import dump_yaml
from multicritic_ppo.runs import LOG_ROOT, resolve_run, resume_checkpoint, run_lock
from training import (EXIT_STOPPED, SignalStop, check_flags, distributed_overrides, flag_overrides, learn_stages,
                      load_config, prepare_run_dir, start_iterations, start_runner)

__all__ = ["EXIT_STOPPED", "main", "parse_args"]


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", required=True, help="registered task (a task file cfg/<task>.yaml)")
    p.add_argument("--num_envs", type=int)
    p.add_argument("--max_iterations", type=int)
    p.add_argument("--max_minutes", type=float, help="stop after the iteration at which the run's training wall time "
                   "(every sitting) reaches this many minutes (train.max_minutes)")
    p.add_argument("--seed", type=int)
    p.add_argument("--device", help="torch device of the MDP and the networks, e.g. cpu or cuda:0")
    p.add_argument("--backend", choices=["mujoco", "warp"], help="physics backend (env.sim.backend)")
    p.add_argument("--resume", metavar="RUN", help="run folder (or checkpoint file) to continue")
    p.add_argument("--init", metavar="RUN", help="warm start from the actor and critics of a run folder (its latest "
                   "checkpoint) or checkpoint of any task with the same networks (train.init_checkpoint)")
    p.add_argument("--run_name", default="", help="suffix of the run folder")
    p.add_argument("--log_root", default=LOG_ROOT)
    p.add_argument("--print-config", dest="print_config", action="store_true", help="print the merged config")
    p.add_argument("--distill", action="store_true", help="distil a student from --teacher")
    p.add_argument("--teacher", metavar="RUN", help="teacher run folder or checkpoint (with --distill)")
    p.add_argument("overrides", nargs="*", help="dotted overrides key.path=value")
    return p.parse_args(argv)


def main(argv=None) -> str | None:
    """Train; returns the run folder (None with ``--print-config``). Stopped by a signal, it raises
    ``SystemExit(EXIT_STOPPED)`` once the save and the exports are written (``SignalStop``)."""
    args = parse_args(argv)
    check_flags(args)
    overrides = [*args.overrides, *flag_overrides(args), *distributed_overrides(args)]
    resume = resume_checkpoint(resolve_run(args.resume, args.log_root, args.task)) if args.resume else None
    start, teacher = start_iterations(args, resume)  # the task's stage at this iteration
    task_cfg = load_config(args, overrides, start, teacher)
    if args.print_config:
        print(dump_yaml(task_cfg), end="")
        return None
    seed = task_cfg.train.seed
    torch.manual_seed(seed)
    np.random.seed(seed)
    main_rank = int(os.environ.get("RANK", "0")) == 0  # under torchrun only rank 0 writes the run folder
    run_dir = None
    with SignalStop() as stop, contextlib.ExitStack() as held:
        if resume and main_rank:  # before anything is written there: a folder another process trains is refused
            held.enter_context(run_lock(os.path.dirname(resume)))
        # everything the run depends on (task, config, device, checkpoint, teacher) is checked before anything is
        # written: a failed start creates no folder, a failed resume leaves its folder as it was
        runner = start_runner(args, task_cfg, resume)
        if main_rank:
            run_dir = prepare_run_dir(args, task_cfg, runner, resume, held.enter_context)
        print(f"run folder: {run_dir}")
        runner = learn_stages(args, overrides, task_cfg, runner, run_dir, stop)
        if run_dir is not None:
            paths = runner.export(os.path.join(run_dir, "exports"))
            print("exported: " + ", ".join(paths.values()))
    if stop.received is not None:
        print(f"stopped by {signal.Signals(stop.received).name}, saved: exit status {EXIT_STOPPED} (--resume goes on)")
        raise SystemExit(EXIT_STOPPED)
    return run_dir


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
