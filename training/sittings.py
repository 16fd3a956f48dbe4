"""One invocation of ``train.py`` as a library: the task config at an iteration (its stage; a student's over its
teacher's), the runner with its resume, warm start or teacher, the run folder and its sitting configs, and the
learning loop that rebuilds the env at each stage boundary (docs/design.md, "Stages")."""

from __future__ import annotations

import os
import sys

from cfg import ConfigError
from multicritic_ppo.runs import (latest_checkpoint, new_run_dir, remove_unfinished_files, report_resume_changes,
                                  resolve_run, run_lock, sitting_config_name, write_config)

from .signals import SignalStop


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
    if resumed:
        check_resumed_mode(resume, resumed, args.distill)
    own = completed_iterations(resumed) if resumed else 0
    if not args.distill:
        return own, None
    if resumed:
        return own, last_trained(int(resumed.get("curriculum_offset", 0)))
    return own, last_trained(curriculum_iteration(read_checkpoint(teacher_checkpoint(args))))


def check_resumed_mode(path: str, resumed: dict, distill: bool) -> None:
    """A run resumes as what it was: a policy run without ``--distill``, a student with it (exits 2 otherwise;
    checkpoints without a recorded mode are left to the runner's full check)."""
    mode = (resumed.get("meta") or {}).get("mode")
    if mode == "rl" and distill:
        sys.exit(f"{path} is a policy run's checkpoint: --resume goes on with that run (leave out --distill); a new "
                 "student is --distill --teacher <this run> without --resume")
    if mode == "distillation" and not distill:
        sys.exit(f"{path} is a student's checkpoint: resume it with --distill --teacher <its teacher>")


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
