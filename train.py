"""Train a policy: multi-critic PPO (or the single-critic ablation), or distil a student
(docs/design.md, "Run folders and checkpoints").

    python train.py --task anymal_d_arm_stand --num_envs 64 --max_iterations 5
    python train.py --task anymal_d_arm rewards.loco.scale=5 algorithm.multi_critic=false
    python train.py --task anymal_d_arm --resume logs/anymal_d_arm/2026-12-13_10-00-00_baseline
    python train.py --task anymal_d_arm --init checkpoints/anymal_d_arm_stand_cpu/model.pt
    python train.py --task anymal_d_arm --distill --teacher logs/anymal_d_arm/<run>
    python train.py --task anymal_d_arm --print-config

Overrides are dotted paths into the task file, with YAML-parsed values; ``env.`` / ``train.`` may be left
out when the key is unambiguous. Runs go to ``logs/<task>/<timestamp>_<run_name>/`` with the resolved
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
import sys

import numpy as np
import torch

from cfg import ConfigError, dump_yaml
from multicritic_ppo.runs import (LOG_ROOT, latest_checkpoint, new_run_dir, remove_unfinished_files,
                                  report_resume_changes, resolve_run, resume_checkpoint, run_lock, sitting_config_name,
                                  write_config)

EXIT_STOPPED = 75  # stopped by SIGTERM / SIGINT during training, saved (sysexits' EX_TEMPFAIL: run it again)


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


class SignalStop:
    """SIGTERM (a plain ``kill``, a scheduler's preemption) and SIGINT (Ctrl-C) while ``train.py`` runs. The first
    one during training stops it the way Ctrl-C does (a ``KeyboardInterrupt``: the runner saves its last completed
    iteration, ``main`` writes the exports, then exits ``EXIT_STOPPED``). Any other -- a second one, or one outside
    ``learning()`` (set-up, a stage's rebuild, the export) -- exits at once with status 128 + signal, as a
    ``SystemExit`` through the ``finally``s on the way: the temporary file of a write in progress is removed, the
    run folder's lock released, and every file written before stays whole."""

    def __init__(self) -> None:
        self.training = False  # True inside ``learning()``
        self.received: int | None = None  # the signal that stopped training
        self._previous: dict = {}

    @contextlib.contextmanager
    def learning(self):
        """The block in which the runner learns (and saves on a ``KeyboardInterrupt``)."""
        self.training = True
        try:
            yield
        finally:
            self.training = False

    def _handle(self, signum, frame) -> None:
        if self.training and self.received is None:
            self.received = signum
            raise KeyboardInterrupt(f"signal {signum}")
        print(f"\n{signal.Signals(signum).name}: stopping now, exit status {128 + signum}", file=sys.stderr)
        raise SystemExit(128 + signum)

    def __enter__(self) -> "SignalStop":
        self._previous = {sig: signal.signal(sig, self._handle) for sig in (signal.SIGTERM, signal.SIGINT)}
        return self

    def __exit__(self, *exc) -> None:
        for sig, old in self._previous.items():
            signal.signal(sig, old)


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


def build_runner(args, task_cfg, run_dir: str | None):
    from envs import LocoManipEnv, RslRlVecEnv
    from multicritic_ppo import Runner, to_rsl_rl, to_rsl_rl_distillation

    device = task_cfg.train.device
    env = RslRlVecEnv(LocoManipEnv(task_cfg.env, device=device))
    make_cfg = to_rsl_rl_distillation if args.distill else to_rsl_rl
    meta = {"task": args.task, "mode": "distillation" if args.distill else "rl"}
    return Runner(env, make_cfg(task_cfg.train, args.run_name), log_dir=run_dir, device=device, meta=meta)


def learn_stages(args, overrides: list[str], task_cfg, runner, run_dir: str | None, stop: SignalStop):
    """``train.max_iterations`` iterations (or up to the wall-time budget, or a signal: ``stop``), stage by stage:
    at a stage's first iteration the env and runner are rebuilt with that stage's settings and resume from the
    checkpoint the last stage ended with (its sitting config written as a resume's is). Returns the runner of the
    last stage."""
    from envs.tasks import next_boundary, stage_names

    left = task_cfg.train.max_iterations
    teacher = last_trained(runner.curriculum_offset) if args.distill else None  # a student's: its teacher's stage
    while True:
        done = runner.completed_iterations
        end = next_boundary(task_cfg, done, args.distill)
        part = left if end is None else min(left, end - done)
        with stop.learning():
            runner.learn(part, init_at_random_ep_len=True)
        left -= runner.completed_iterations - done
        if end is None or runner.completed_iterations != end or left <= 0 or stop.received is not None:
            return runner
        if int(os.environ.get("WORLD_SIZE", "1")) > 1:  # the ranks would rebuild apart; a --resume starts the stage
            print(f"stage boundary at iteration {end}: under torchrun, resume the run to go on with the next stage")
            return runner
        task_cfg = load_config(args, overrides, end, teacher)
        checkpoint = latest_checkpoint(run_dir) if run_dir else None
        print(f"stage '{stage_names(task_cfg, end, teacher)}' from iteration {end}: rebuilding the env"
              + (f", resuming {checkpoint}" if checkpoint else ""))
        writer = runner.logger.writer
        if writer is not None and hasattr(writer, "close"):
            writer.close()
        runner = build_runner(args, task_cfg, None)
        if run_dir is not None:
            runner.load(checkpoint)
            report_resume_changes(run_dir, task_cfg, checkpoint)
            write_config(run_dir, task_cfg, "config_resumed.yaml")
            write_config(run_dir, task_cfg, sitting_config_name(runner.completed_iterations))
            runner.logger.log_dir = run_dir


def start_iterations(args, resume: str | None) -> tuple[int, int | None]:
    """(the run's own completed iterations, for a student the last iteration its teacher trained, else None),
    read before the runner exists: a resumed run's from its checkpoint (a resumed student keeps the teacher
    iteration it started from), a new student's teacher's from the teacher's checkpoint."""
    from multicritic_ppo.runner import completed_iterations, curriculum_iteration, read_checkpoint

    resumed = read_checkpoint(resume) if resume else None
    own = completed_iterations(resumed) if resumed else 0
    if not args.distill:
        return own, None
    if resumed:
        return own, last_trained(int(resumed.get("curriculum_offset", 0)))
    return own, last_trained(curriculum_iteration(read_checkpoint(teacher_checkpoint(args))))


def last_trained(completed: int) -> int:
    """The index of the last iteration of ``completed`` ones: the stage a teacher ended in is that iteration's
    (its completed count is the next iteration's, which may start a stage it never trained in)."""
    return max(completed - 1, 0)


def teacher_checkpoint(args) -> str:
    return latest_checkpoint(resolve_run(args.teacher, args.log_root, args.task))


def load_config(args, overrides: list[str], iteration: int, teacher_iteration: int | None = None):
    """The task config of this invocation at its own ``iteration``: its stage, or a student's (with its
    teacher's ``teacher_iteration``) its teacher's stage and its own distillation stage; checked: exits 2 on a
    bad one."""
    from envs.tasks import load_task

    try:
        if teacher_iteration is None:
            task_cfg = load_task(args.task, overrides, iteration=iteration)
        else:
            task_cfg = load_task(args.task, overrides, iteration=teacher_iteration, student_iteration=iteration)
    except (ConfigError, FileNotFoundError) as err:
        sys.exit(f"error: {err}")
    if args.print_config:
        return task_cfg
    from multicritic_ppo import check_device

    check_device(task_cfg.train.device)
    if task_cfg.train.max_iterations < 0:
        sys.exit(f"error: max_iterations must be >= 0 (0: export the loaded policy only), got "
                 f"{task_cfg.train.max_iterations}")
    return task_cfg


def start_runner(args, task_cfg, resume: str | None):
    """The runner with the resumed checkpoint, the warm start or the teacher loaded."""
    runner = build_runner(args, task_cfg, None)
    if resume:
        runner.load(resume)
        print(f"resumed {resume} after {runner.completed_iterations} iterations")
    elif task_cfg.train.init_checkpoint and not args.distill:
        init = latest_checkpoint(resolve_run(task_cfg.train.init_checkpoint, args.log_root, args.task))
        runner.warm_start(init, task_cfg.train.init_action_std)
        std = task_cfg.train.init_action_std
        print(f"warm start: actor and critics of {init}" + (f", action std {std}" if std is not None else ""))
    if args.distill:
        teacher, kept = teacher_checkpoint(args), runner.curriculum_offset if resume else None
        runner.load_teacher(teacher)
        print(f"teacher: {teacher}")
        if kept is not None and kept != runner.curriculum_offset:
            print(f"warning: the teacher has {runner.curriculum_offset} iterations now, this student started from "
                  f"its {kept}: the student keeps the curricula and stage of {kept}")
            runner.curriculum_offset = kept
    return runner


def prepare_run_dir(args, task_cfg, runner, resume: str | None, hold) -> str:
    """The run folder with this sitting's config files, the runner logging into it: a resumed run's (locked
    before), or a new one, locked through ``hold`` (``ExitStack.enter_context``)."""
    if resume:
        run_dir = os.path.dirname(resume)
        report_resume_changes(run_dir, task_cfg, resume)
        remove_unfinished_files(run_dir)
    else:
        run_dir = new_run_dir(args.log_root, args.task, args.run_name)
        hold(run_lock(run_dir))
    write_config(run_dir, task_cfg, "config.yaml" if not resume else "config_resumed.yaml")
    if resume:  # and as this sitting's own, which its checkpoints are evaluated and shipped with
        write_config(run_dir, task_cfg, sitting_config_name(runner.completed_iterations))
    runner.logger.log_dir = run_dir  # the runner was built before its folder existed
    return run_dir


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
