"""What an evaluation is asked to do: ``play.py``'s command line checked once (a clear one-line error before
anything loads) and resolved into ``Options``, which every mode (``evaluation.modes``) reads; and the one place
output folders are chosen (``output_dir``)."""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field

from envs.eval.perturb import Perturbation

from .loading import DEFAULT_CHECKPOINT, DEFAULT_LEGS, DEFAULT_STUDENT, checkpoint_info

DEFAULT_STARTS = 32  # random initial states per run: a 5 % fall rate shows as ~1.6 falls per path
DEFAULT_DEPLOY_STARTS = 4  # the deployment loop: one env at a time, at two physics settings
DEFAULT_SUITES = "linear,circle,semicircle"


@dataclass(frozen=True)
class Options:
    """The resolved options of one ``play.py`` call (``resolve``)."""

    checkpoint: str | None = None  # --checkpoint
    run: str | None = None  # --run: its latest checkpoint
    onnx: str | None = None  # --onnx: the deploy loop
    task: str | None = None
    overrides: tuple[str, ...] = ()
    device: str = "cpu"
    allow_task_mismatch: bool = False
    progress: bool = True
    suites: str | None = None  # --eval: comma list, "all" or None (the mode's default)
    paths: tuple[str, ...] = ()  # --path files
    states: str | None = None  # comma list or None (the mode's default)
    starts: int = DEFAULT_STARTS
    max_duration: float | None = None
    perturbation: Perturbation = field(default_factory=Perturbation)  # --perturb (none: the empty one)
    robustness_set: tuple = ()  # --robustness' perturbations (default the standard set)
    run_suites: bool = False  # the suites run (after an export: only when asked for)
    run_robustness: bool = False  # the robustness table runs
    controllers: tuple = ()  # --compare: envs.eval.compare.Controller
    legs: str = DEFAULT_LEGS  # --compare: the decoupled baseline's legs
    run_targets: bool = False
    student: str | None = None
    export: tuple[str, ...] = ()
    video: str | None = None
    viewer: bool = False
    out: str | None = None
    timestep: float = 0.001  # --onnx: the deploy loop's other physics
    solver: str = "newton"
    controller: str = "policy"  # --onnx: what the deploy loop runs

    def state_names(self) -> list[str]:
        """--states, default standing (both with --compare)."""
        return [s for s in (self.states or ("standing,walking" if self.controllers else "standing")).split(",") if s]


def resolve(args) -> Options:
    """Options of ``play.py``'s parsed ``args``: files, device, starts, perturbations and the modes' rules
    checked (``sys.exit`` with a one-line error, or FileNotFoundError naming the file); which of the
    robustness table, the targets and the student run decided."""
    from envs.eval.perturb import STANDARD, parse

    for flag, path in (("--onnx", args.onnx), ("--checkpoint", args.checkpoint)):
        if path and not os.path.isfile(path):
            raise FileNotFoundError(f"{flag} {path}: no such file")
    starts = args.starts if args.starts is not None else DEFAULT_DEPLOY_STARTS if args.onnx else DEFAULT_STARTS
    if not args.onnx:
        from multicritic_ppo import check_device

        check_device(args.device)
    if starts < 1:
        sys.exit(f"error: --starts must be >= 1, got {starts}")
    specs = STANDARD if args.robustness in (None, "standard") else [s for s in args.robustness.split(";") if s]
    try:
        perturbation = parse(args.perturb or "")
        robustness_set = tuple(parse(s) for s in specs)
    except ValueError as err:
        sys.exit(f"error: {err}")
    if args.robustness is not None and args.no_robustness:
        sys.exit("error: --robustness and --no-robustness contradict each other")
    if args.robustness is not None and not [p for p in robustness_set if p.values]:
        sys.exit(f"error: --robustness '{args.robustness}' names no perturbation; e.g. --robustness "
                 "'push=0.5,every=3;latency=1' (the unperturbed baseline is always run)")
    legs = args.legs or DEFAULT_LEGS
    controllers = _controllers(args, legs) if args.compare else ()
    plain = not (args.eval or args.path or args.perturb or args.export or args.video or args.viewer or args.onnx
                 or args.compare)
    run_targets = not args.no_targets and (args.targets or (plain and args.robustness is None))
    if args.targets and args.no_targets:
        sys.exit("error: --targets and --no-targets contradict each other")
    if args.targets and (args.onnx or args.compare or args.perturb or args.export or args.video or args.viewer):
        sys.exit("error: --targets evaluates in the env unperturbed: leave out --onnx, --compare, --perturb, --export, "
                 "--video and --viewer (--eval / --path / --states / --starts choose its runs)")
    run_robustness = not args.no_robustness and (args.robustness is not None or plain or run_targets)
    student = _student(args, run_targets)
    if args.controller and not args.onnx:
        sys.exit("error: --controller picks what the --onnx deployment loop runs; in the env use --compare")
    if args.onnx and (args.perturb or args.robustness):
        sys.exit("error: --perturb and --robustness evaluate in the env (--run / --checkpoint), not the --onnx loop")
    return Options(
        checkpoint=args.checkpoint, run=args.run, onnx=args.onnx, task=args.task, overrides=tuple(args.overrides),
        device=args.device, allow_task_mismatch=args.allow_task_mismatch, progress=not args.no_progress,
        suites=args.eval, paths=tuple(args.path), states=args.states, starts=starts, max_duration=args.max_duration,
        perturbation=perturbation, robustness_set=robustness_set,
        run_suites=bool(args.eval or args.path or args.video or args.perturb or not (args.export or args.robustness)),
        run_robustness=run_robustness, controllers=controllers, legs=legs, run_targets=run_targets, student=student,
        export=tuple(args.export.split(",")) if args.export else (), video=args.video, viewer=args.viewer,
        out=args.out, timestep=args.timestep, solver=args.solver, controller=args.controller or "policy")


def _controllers(args, legs: str) -> tuple:
    """--compare's controllers; it runs in the env on its own, and the decoupled baseline needs its legs."""
    from envs.eval.compare import parse as parse_controllers

    try:
        controllers = tuple(parse_controllers(args.compare))
    except ValueError as err:
        sys.exit(f"error: {err}")
    if args.onnx or args.robustness or args.video or args.viewer or args.export:
        sys.exit("error: --compare runs in the env on its own: leave out --onnx, --robustness, --video, "
                 "--viewer and --export")
    if "decoupled" in args.compare.split(",") and not os.path.isfile(legs):
        raise FileNotFoundError(f"--legs {legs}: no such file (the decoupled baseline's legs policy)")
    return controllers


def _student(args, run_targets: bool) -> str | None:
    """--student's checkpoint (a run folder: its latest), only with the targets; by default the shipped
    student of the shipped policy's task, when the shipped policy is evaluated."""
    from multicritic_ppo.runs import latest_checkpoint

    student = latest_checkpoint(args.student) if args.student and os.path.isdir(args.student) else args.student
    if student and not os.path.isfile(student):
        raise FileNotFoundError(f"--student {student}: no such file or run folder")
    if student and not run_targets:
        sys.exit("error: --student is evaluated by --targets")
    if (run_targets and not student and not (args.run or args.checkpoint) and os.path.isfile(DEFAULT_STUDENT)
            and checkpoint_info(DEFAULT_STUDENT)[0] == checkpoint_info(DEFAULT_CHECKPOINT)[0]):
        return DEFAULT_STUDENT  # the shipped student of the shipped policy's task
    return student


def output_dir(opts: Options, base: str, mode: str) -> str:
    """The folder ``mode`` writes to: ``--out``, else beside ``base`` (the checkpoint's or the ONNX's folder):
    ``eval`` (``eval_<perturbation>`` for a perturbed suites run, beside the unperturbed one), ``eval_compare``
    for --compare; exports go to ``exports`` under ``--out`` or ``base``."""
    if mode == "export":
        return os.path.join(opts.out or base, "exports")
    if opts.out:
        return opts.out
    if mode == "compare":
        return os.path.join(base, "eval_compare")
    if mode == "suites" and opts.perturbation.values:
        return os.path.join(base, f"eval_{opts.perturbation.name.replace(',', '_')}")
    return os.path.join(base, "eval")
