"""What an evaluation is asked to do: ``play.py``'s command line checked once (a clear one-line error before
anything loads) and resolved into ``Options``, which every mode (``evaluation.modes``) reads; and the one place
output folders are chosen (``output_dir``)."""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, field

from envs.eval.perturb import Perturbation

from .environment import Ground

from .loading import DEFAULT_CHECKPOINT, DEFAULT_LEGS, DEFAULT_STUDENT, check_legs, checkpoint_info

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
    ground: Ground = field(default_factory=Ground)  # --terrain / --terrain-level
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
    overwrite: bool = False  # --overwrite: an output folder that holds files is set aside, not refused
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
    _check_lists(args)
    _check_paths_and_duration(args)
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
    names = [p.name for p in robustness_set]
    if len(set(names)) < len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        sys.exit(f"error: --robustness '{args.robustness}' names {', '.join(twice)} twice: each perturbation is one row")
    if args.robustness is not None and args.no_robustness:
        sys.exit("error: --robustness and --no-robustness contradict each other")
    if args.robustness is not None and not [p for p in robustness_set if p.values]:
        sys.exit(f"error: --robustness '{args.robustness}' names no perturbation; e.g. --robustness "
                 "'push=0.5,every=3;latency=1' (the unperturbed baseline is always run)")
    ground = _ground(args)
    legs = args.legs or DEFAULT_LEGS
    controllers = _controllers(args, legs) if args.compare else ()
    plain = not (args.eval or args.path or args.perturb or args.export or args.video or args.viewer or args.onnx
                 or args.compare or args.terrain)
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
    if args.onnx:
        _check_card(args.onnx, args.controller or "policy")
    if args.onnx and (args.perturb or args.robustness):
        sys.exit("error: --perturb and --robustness evaluate in the env (--run / --checkpoint), not the --onnx loop")
    return Options(
        checkpoint=args.checkpoint, run=args.run, onnx=args.onnx, task=args.task, overrides=tuple(args.overrides),
        device=args.device, allow_task_mismatch=args.allow_task_mismatch, progress=not args.no_progress,
        suites=args.eval, paths=tuple(args.path), states=args.states, starts=starts, max_duration=args.max_duration,
        perturbation=perturbation, ground=ground, robustness_set=robustness_set,
        run_suites=bool(args.eval or args.path or args.video or args.perturb or not (args.export or args.robustness)),
        run_robustness=run_robustness, controllers=controllers, legs=legs, run_targets=run_targets, student=student,
        export=tuple(args.export.split(",")) if args.export else (), video=args.video, viewer=args.viewer,
        out=args.out, overwrite=args.overwrite, timestep=args.timestep, solver=args.solver, controller=args.controller or "policy")


def _check_lists(args) -> None:
    """A comma-list option that is given names something: --eval "" would otherwise run the default protocol."""
    examples = {"--eval": "linear,circle", "--compare": "policy,decoupled,wbik", "--states": "standing,walking",
                "--export": "onnx,jit"}
    for flag, value in (("--eval", args.eval), ("--compare", args.compare), ("--states", args.states),
                        ("--export", args.export)):
        if value is not None and not [s for s in value.split(",") if s.strip()]:
            sys.exit(f"error: {flag} '{value}' names nothing; e.g. {flag} {examples[flag]}")


def _check_paths_and_duration(args) -> None:
    """Every --path file reads as a path (deploy.trajectories.load_path), and --max-duration leaves a scored
    phase: an evaluation run spends its first APPROACH_S + SETTLE_S seconds reaching the path's start."""
    from deploy.trajectories import APPROACH_S, SETTLE_S, load_path

    for file in args.path:
        try:
            load_path(file)
        except ValueError as err:
            sys.exit(f"error: --path {err}")
    lead = APPROACH_S + SETTLE_S
    if args.max_duration is not None and not (math.isfinite(args.max_duration) and args.max_duration > lead):
        sys.exit(f"error: --max-duration {args.max_duration:g} s ends before any scored step: every run first "
                 f"approaches its path's start ({APPROACH_S:g} s) and settles ({SETTLE_S:g} s); give more than "
                 f"{lead:g} s")


def _ground(args) -> Ground:
    """--terrain / --terrain-level: the ground of the env suites, the robustness table and --compare."""
    if args.terrain_level is not None and args.terrain_level < 0:
        sys.exit(f"error: --terrain-level must be >= 0, got {args.terrain_level}")
    try:
        ground = Ground(args.terrain or "plane", args.terrain_level)
    except ValueError as err:
        sys.exit(f"error: {err}")
    if args.terrain and args.targets:
        sys.exit("error: --targets runs both grounds itself (the plane, and the hardest rough level for its "
                 "rough-terrain rows): leave out --terrain, or ask for --eval / --compare / --robustness")
    return ground


def _check_card(onnx: str, controller: str) -> None:
    """The ONNX's deployment card fits what the deploy loop is asked to run: the policy needs a whole-body
    policy, the decoupled baseline a legs-only one (``deploy.controller.Card.controls``)."""
    from deploy.controller import Card

    try:
        card = Card.from_file(onnx)
    except ValueError as err:
        sys.exit(f"error: --onnx {onnx}: {err}")
    need = {"policy": "whole body", "decoupled": "legs"}.get(controller)
    if need is not None and card.controls != need:
        hint = ("run it as the decoupled baseline's legs: --controller decoupled" if card.controls == "legs" else
                "the decoupled baseline needs a legs-only policy (env.actions.hold_arm), e.g. "
                "checkpoints/anymal_d_arm_walk_cpu/exports/policy.onnx")
        sys.exit(f"error: --onnx {onnx} ({card.describe()}) cannot run as --controller {controller}, which needs a "
                 f"policy that controls the {need}: {hint}")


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
    if "decoupled" in args.compare.split(","):
        if not os.path.isfile(legs):
            raise FileNotFoundError(f"--legs {legs}: no such file (the decoupled baseline's legs policy)")
        check_legs(legs)  # before the first controller runs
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
    teacher = args.checkpoint or (latest_checkpoint(args.run) if args.run else DEFAULT_CHECKPOINT)
    if student and os.path.isfile(teacher) and not args.allow_task_mismatch:
        (s_task, s_it, _), (t_task, _, _) = checkpoint_info(student), checkpoint_info(teacher)
        if s_task and t_task and s_task != t_task:
            sys.exit(f"error: --student {student} was trained on the task {s_task} (iteration {s_it}), the policy "
                     f"{teacher} on {t_task}: a student is compared with its own teacher's task "
                     "(--allow-task-mismatch to compare anyway)")
    if (run_targets and not student and not (args.run or args.checkpoint) and os.path.isfile(DEFAULT_STUDENT)
            and checkpoint_info(DEFAULT_STUDENT)[0] == checkpoint_info(DEFAULT_CHECKPOINT)[0]):
        return DEFAULT_STUDENT  # the shipped student of the shipped policy's task
    return student


def output_dir(opts: Options, base: str, mode: str) -> str:
    """The folder ``mode`` writes to: ``--out``, else beside ``base`` (the checkpoint's or the ONNX's folder):
    ``eval`` (``eval_<perturbation>`` for a perturbed suites run, beside the unperturbed one), ``eval_compare``
    for --compare, each with ``_rough`` (the hardest level) or ``_rough<level>`` on rough ground; exports go to ``exports`` under ``--out`` or ``base``."""
    if mode == "export":
        return os.path.join(opts.out or base, "exports")
    if opts.out:
        return opts.out
    ground = "" if opts.ground.type == "plane" else f"_rough{'' if opts.ground.level is None else opts.ground.level}"
    if mode == "compare":
        return os.path.join(base, f"eval_compare{ground}")
    if mode == "suites" and opts.perturbation.values:
        return os.path.join(base, f"eval_{opts.perturbation.name.replace(',', '_')}{ground}")
    return os.path.join(base, f"eval{ground}")


def planned_outputs(opts: Options, base: str) -> dict[str, str]:
    """The folder of every mode this call will run (play.py's dispatch order), so all are checked first."""
    if opts.controllers:
        return {"compare": output_dir(opts, base, "compare")}
    out = {"export": output_dir(opts, base, "export")} if opts.export else {}
    if opts.viewer:
        return out
    if opts.run_targets:
        return {**out, "targets": output_dir(opts, base, "targets")}
    if opts.run_suites:
        out["suites"] = output_dir(opts, base, "suites")
    if opts.run_robustness:
        out["robustness"] = output_dir(opts, base, "robustness")
    return out


def prepare_outputs(opts: Options, folders, export: tuple[str, int, str | None] | None = None) -> None:
    """Before anything runs: every output folder in ``folders`` can be written, and none holds files this
    evaluation would mix with its own. A folder with files is refused with one line naming it, unless
    ``--overwrite``, which sets it aside whole as ``<folder>.replaced-<time>``. ``export`` (folder, iteration,
    task): an export folder may already hold the export of the same iteration of the same task (it is rewritten
    alike), never another's."""
    from cfg.files import replaced_name, unwritable_reason

    folders = sorted({os.path.abspath(f) for f in folders}, key=len)
    for folder in folders:
        reason = unwritable_reason(folder)
        if reason:
            sys.exit(f"error: cannot write the evaluation's output into {folder}: {reason} (--out)")
    export_dir = os.path.abspath(export[0]) if export else None
    taken = [f for f in folders if os.path.isdir(f) and os.listdir(f)
             and not (f == export_dir and _same_export(f, export[1], export[2]))]
    if taken and not opts.overwrite:
        f = taken[0]
        held = sorted(os.listdir(f))
        sys.exit(f"error: {f} already holds {', '.join(held[:4])}{', ...' if len(held) > 4 else ''} (an earlier "
                 "evaluation or export): --out another folder, or --overwrite to set it aside as "
                 f"{os.path.basename(f)}.replaced-<time>")
    moved = []
    for f in taken:
        if not any(f.startswith(m + os.sep) for m in moved) and os.path.isdir(f):
            aside = replaced_name(f)
            os.rename(f, aside)
            moved.append(f)
            print(f"--overwrite: the earlier {f} is kept as {aside}")


def _same_export(folder: str, iteration: int, task: str | None) -> bool:
    """Whether ``folder`` holds only an export (policy.onnx and policy.pt) of ``iteration`` of ``task``."""
    from deploy.controller import Card

    onnx = os.path.join(folder, "policy.onnx")
    if not set(os.listdir(folder)) <= {"policy.onnx", "policy.pt"} or not os.path.isfile(onnx):
        return False
    try:
        card = Card.from_file(onnx)
    except Exception:  # noqa: BLE001 -- any file that is no readable card is not the same export
        return False
    return card.iteration == iteration and (card.task is None or task is None or card.task == task)
