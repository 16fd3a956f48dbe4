"""Run a trained policy: the paper's evaluation suite, plots, video, viewer, export
(docs/design.md, "Evaluation protocol").

    python play.py                        # the shipped policy: the targets suites, robustness, deploy loop, targets.md
    python play.py --run logs/anymal_d_arm_stand/<run> --eval linear,circle --out eval/
    python play.py --checkpoint model_1000.pt --task anymal_d_arm --eval all --states standing,walking
    python play.py --run <run> --export onnx,jit
    python play.py --run <run> --video out.mp4                # headless (MUJOCO_GL=egl or osmesa)
    python play.py --run <run> --viewer                       # MuJoCo's viewer where a display exists
    python play.py --onnx policy.onnx --task anymal_d_arm_stand --eval linear   # torch-free deployment loop
    python play.py --run <run> --eval circle --perturb push=0.5,every=3          # one perturbation
    python play.py --run <run> --robustness                                      # the standard robustness table
    python play.py --compare policy,decoupled,wbik    # the paper's controller comparison (its Table 3)

Evaluation runs every run of the suites (``envs.eval.suites``) from ``--starts`` random initial states
(32 by default; one env each, batched) on flat ground without randomization, with the command frame the
policy was trained with at its iteration, and counts falls by one fixed definition (``deploy.fall``);
results go to ``--out`` (default ``<run>/eval``): ``metrics.json`` (a record per run and start),
``tables.md`` (mean ± std over starts, falls/starts, torso height) and one PNG per run (start 0).
``--perturb`` runs them under a perturbation (``envs.eval.perturb``; default output ``<run>/eval_<perturbation>``,
e.g. ``eval_push=0.5_every=3``); ``--robustness`` (on by default when no
suite, path, perturbation, export or video is asked for, and with ``--targets``) writes ``robustness.md`` / ``robustness.json``: the
lines at 0.1 m/s under each perturbation of a standard set and unperturbed, from the same starts.
``--targets`` (on in a plain ``play.py``: nothing but ``--run`` / ``--checkpoint`` / ``--starts`` / ``--states`` /
``--student`` asked for) runs the walk-and-reach targets' suites, the robustness table, the student (``--student``)
on the same runs and starts and the deploy loop at 400 Hz and 1 kHz, and writes ``targets.md``
(``envs.eval.targets``); ``--robustness`` alone runs the robustness table only.
``--compare`` runs controllers side by side (``envs.eval.compare``: the policy, the decoupled baseline -- the
legs-only policy of ``--legs`` with the DLS arm IK -- and the whole-body IK) on the same suites (default
linear, circle, workspace sweep; standing and walking) and starts, and writes the Table-3-shaped
``comparison.md`` with the paper's numbers beside ours (default output ``<run>/eval_compare``).
"""

from __future__ import annotations

import argparse
import os
import sys

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must be set before MuJoCo is imported

from cfg import ConfigError

DEFAULT_CHECKPOINT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "checkpoints", "anymal_d_arm_cpu",
                                  "model.pt")  # the walk-and-reach teacher
EVAL_OVERRIDES = ["env.randomization.enabled=false", "env.terrain.type=plane", "env.sim.episode_length_s=1000.0"]
DEFAULT_LEGS = os.path.join(os.path.dirname(os.path.dirname(DEFAULT_CHECKPOINT)), "anymal_d_arm_walk_cpu", "model.pt")
DEFAULT_STUDENT = os.path.join(os.path.dirname(os.path.dirname(DEFAULT_CHECKPOINT)), "anymal_d_arm_cpu_student", "model.pt")
TARGET_SUITES = "linear,circle,semicircle,rotation,chicken_head"  # what the targets table (envs.eval.targets) reads
WALKING_SUITES = ("chicken_head",)  # walking runs whatever --states say: left out for a standing policy
DEFAULT_STARTS = 32  # random initial states per run: a 5 % fall rate shows as ~1.6 falls per path
DEFAULT_DEPLOY_STARTS = 4  # the deployment loop: one env at a time, at two physics settings


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", help="task (default: the one the checkpoint was trained on)")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--checkpoint", help="a model_<it>.pt file")
    src.add_argument("--run", help="a run folder: its latest checkpoint and its config")
    src.add_argument("--onnx", help="an exported policy.onnx, run by the torch-free deployment loop")
    p.add_argument("--export", help="comma list of onnx, jit")
    p.add_argument("--eval", help="comma list of suites, or 'all' (default: linear,circle,semicircle)")
    p.add_argument("--path", action="append", default=[], metavar="FILE",
                   help="an own EE path (YAML / CSV / npz of times, xyz, quaternions in the task frame; "
                        "deploy.trajectories.load_path), repeatable; alone it replaces the default suites")
    p.add_argument("--states", help="comma list of standing, walking (default: standing; with --compare both)")
    p.add_argument("--starts", type=int,
                   help=f"random initial states per run (reset noise and yaw as in training; default {DEFAULT_STARTS}, "
                        f"with --onnx {DEFAULT_DEPLOY_STARTS})")
    p.add_argument("--perturb", metavar="PERTURBATION", help="evaluate under a perturbation, e.g. push=0.5,every=3 or "
                   "friction=0.4,latency=1 (keys: " + ", ".join(perturb_keys()) + "; envs.eval.perturb)")
    p.add_argument("--robustness", nargs="?", const="standard", metavar="P1;P2",
                   help="the robustness table: the standard perturbations (or these, ';'-separated) against none")
    p.add_argument("--no-robustness", action="store_true", help="skip the robustness table of a plain `play.py`")
    p.add_argument("--compare", metavar="LIST", help="controllers on the same suites and starts, the paper's Table 3: "
                   "comma list of policy, decoupled, wbik (envs.eval.compare)")
    p.add_argument("--legs", help="--compare: the decoupled baseline's legs-only checkpoint (trained with "
                   "env.actions.hold_arm; default: the shipped checkpoints/anymal_d_arm_walk_cpu/model.pt)")
    p.add_argument("--targets", action="store_true",
                   help="the walk-and-reach targets (envs.eval.targets; on in a plain `play.py`): the target suites "
                        f"({TARGET_SUITES}) standing and walking, the robustness table, the student (--student) on "
                        "the same runs, the deploy loop at 400 Hz and 1 kHz, then targets.md")
    p.add_argument("--no-targets", action="store_true", help="skip the targets evaluation of a plain `play.py`")
    p.add_argument("--student", help="--targets: the distilled student's checkpoint or run folder (its latest; default "
                   "with the shipped policy: "
                   "the shipped checkpoints/anymal_d_arm_cpu_student/model.pt, if present)")
    p.add_argument("--out", help="output folder (default: <run>/eval; with --onnx: <onnx folder>/eval)")
    p.add_argument("--max-duration", type=float, help="cut every evaluation batch after this many seconds")
    p.add_argument("--video", help="write an mp4 of the first evaluation run")
    p.add_argument("--viewer", action="store_true", help="interactive MuJoCo viewer")
    p.add_argument("--device", default="cpu")
    p.add_argument("--timestep", type=float, default=0.001, help="--onnx: physics step of the sim-to-sim run [s]")
    p.add_argument("--solver", default="newton", choices=["newton", "cg", "pgs"], help="--onnx: its solver")
    p.add_argument("--controller", choices=["policy", "decoupled", "wbik"],
                   help="--onnx: run a baseline in the deployment loop (decoupled: the ONNX is its legs-only policy; "
                        "wbik: the ONNX's robot card only; deploy.baselines.loop; default policy)")
    p.add_argument("--allow-task-mismatch", action="store_true", help="load a checkpoint of another task")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("overrides", nargs="*", help="dotted overrides of the task config")
    return p.parse_args(argv)


def perturb_keys():
    from envs.eval.perturb import KEYS

    return KEYS


def resolve_checkpoint(args) -> str:
    from multicritic_ppo.runs import latest_checkpoint

    if args.run:
        return latest_checkpoint(args.run)
    if args.checkpoint:
        return args.checkpoint
    if not os.path.exists(DEFAULT_CHECKPOINT):
        sys.exit(f"no checkpoint given and the shipped default {DEFAULT_CHECKPOINT} is missing; "
                 "pass --run or --checkpoint")
    return DEFAULT_CHECKPOINT


def load_config(task: str, checkpoint_dir: str, overrides, checkpoint: str | None = None):
    """The run's saved config when it sits next to the checkpoint (same networks; that of the sitting that
    trained ``checkpoint``, default the latest: ``multicritic_ppo.runs.run_config``), else the task's."""
    from cfg import TASKS
    from envs.tasks import load_task, task_from_dict
    from multicritic_ppo.runs import read_run_config

    saved = read_run_config(checkpoint_dir, checkpoint)
    if saved is None:
        return load_task(task, overrides)
    TASKS.get(task)  # a clear error for an unknown task
    return task_from_dict(saved, overrides)


def checkpoint_info(path: str) -> tuple[str | None, int, str]:
    """(task, iteration, mode) of a checkpoint, from its metadata: the iteration whose curricula it was trained at
    last (its completed iterations; a student's count on from its teacher's) and its mode, ``rl`` (a PPO actor)
    or ``distillation`` (a student)."""
    from multicritic_ppo.runner import curriculum_iteration, read_checkpoint

    loaded = read_checkpoint(path)
    meta = loaded.get("meta") or {}
    return meta.get("task"), curriculum_iteration(loaded), meta.get("mode", "rl")


def eval_env_cfg(task_cfg, num_envs: int, perturbation=None):
    """The evaluation env's config: flat, no randomization (but ``perturbation``'s, an ``envs.eval.perturb``
    Perturbation), and terminations that are the evaluation's fall (``deploy.fall``: fixed, not the
    checkpoint's curriculum values). A perturbation the task cannot take is a ConfigError here."""
    from cfg.loader import to_dict
    from deploy import fall
    from envs.tasks import task_from_dict
    from robots import ROBOTS
    from robots.spec import physics_timestep

    sim = task_cfg.env.sim
    timestep = physics_timestep(ROBOTS[task_cfg.env.robot.name], sim.timestep)
    overrides = [*EVAL_OVERRIDES, *fall.env_overrides(), f"env.sim.num_envs={num_envs}",
                 *(perturbation.overrides(timestep, sim.decimation) if perturbation is not None else [])]
    return task_from_dict(to_dict(task_cfg), overrides).env


def make_env(task_cfg, num_envs: int, device: str, iteration: int, perturbation=None):
    """The evaluation env (``eval_env_cfg``) at the checkpoint's iteration."""
    from envs import LocoManipEnv

    env = LocoManipEnv(eval_env_cfg(task_cfg, num_envs, perturbation), device=device)
    env.set_iteration(iteration)
    return env


def load_policy(args, task: str, task_cfg, checkpoint: str, device: str):
    """The deterministic policy of the checkpoint -- a PPO actor, or a distilled student -- and its runner, for
    exports."""
    from envs import RslRlVecEnv
    from multicritic_ppo import Runner, to_rsl_rl, to_rsl_rl_distillation

    _, iteration, mode = checkpoint_info(checkpoint)
    env = RslRlVecEnv(make_env(task_cfg, 1, device, iteration))
    make_cfg = to_rsl_rl_distillation if mode == "distillation" else to_rsl_rl
    runner = Runner(env, make_cfg(task_cfg.train), log_dir=None, device=device, meta={"task": task, "mode": mode})
    # the policy needs the actor (with its normaliser) only: shipped checkpoints carry no optimizer state
    models = {"student": True, "teacher": True} if mode == "distillation" else {"actor": True, "critic": True}
    runner.load(checkpoint, load_cfg={**models, "iteration": True}, allow_other_task=args.allow_task_mismatch)
    return runner.get_inference_policy(device), runner, iteration


def iteration_text(runner, iteration: int) -> str:
    """"iteration N" of a loaded policy: its own iterations, and for a student where its curricula stand (its
    teacher's iterations plus its own, the iteration its evaluation env is set to)."""
    offset = runner.curriculum_offset
    own = f"iteration {iteration - offset}"
    return f"{own}, curricula at {iteration} = its teacher's {offset} + its own" if offset else own


def load_checkpoint(args):
    """(checkpoint path, task, task config, (policy, runner, iteration)) of ``--run`` / ``--checkpoint``."""
    checkpoint = resolve_checkpoint(args)
    saved_task = checkpoint_info(checkpoint)[0]
    task = args.task or saved_task
    if task is None:
        sys.exit(f"{checkpoint} names no task; pass --task")
    try:
        task_cfg = load_config(task, os.path.dirname(os.path.abspath(checkpoint)), args.overrides, checkpoint)
    except (ConfigError, FileNotFoundError) as err:
        sys.exit(f"error: {err}")
    return checkpoint, task, task_cfg, load_policy(args, task, task_cfg, checkpoint, args.device)


def traces(args, policy, task_cfg, iteration: int, runs, perturbation, video_cb=None, policy_for=None):
    """The rollout traces of ``runs`` (batches of one gait and similar durations, ``duration_batches``) under
    ``perturbation``; ``policy_for(env)``, if given, makes the policy of each batch's env (a controller that
    reads the env's state)."""
    from envs.eval import duration_batches, rollout

    batches = [b for gait in sorted({r.gait for r in runs}, key=str)
               for b in duration_batches([r for r in runs if r.gait == gait])]
    for batch in batches:
        env = make_env(task_cfg, len(batch), args.device, iteration, perturbation)
        gait = batch[0].gait or f"{task_cfg.env.commands.gait.gait}, the task's"
        print(f"evaluating {len(batch) // args.starts} runs x {args.starts} starts (gait {gait}, perturbation "
              f"{perturbation.name}) for up to {batch[0].total_duration:.0f} s")
        yield rollout(env, policy_for(env) if policy_for else policy, batch, args.max_duration, progress=not args.no_progress,
                      on_step=video_cb(env) if video_cb else None, seed=task_cfg.env.sim.seed)
        video_cb = None  # the video shows the first batch only


def evaluate(args, policy, task_cfg, iteration: int, out_dir: str, video_cb=None) -> list[dict]:
    from envs.eval import with_starts, write_outputs

    runs = with_starts(eval_runs(args), args.starts)
    recs = None
    for trace in traces(args, policy, task_cfg, iteration, runs, args.perturbation, video_cb):
        recs = write_outputs(trace, out_dir, recs, extra={"perturbation": args.perturbation.name})
    print(open(os.path.join(out_dir, "tables.md")).read())
    print(f"wrote {out_dir}/metrics.json ({len(recs)} records), tables.md and {len(runs) // args.starts} plots")
    return recs


def robustness(args, policy, task_cfg, iteration: int, out_dir: str, perturbations=None) -> list[dict]:
    """The robustness table: ``envs.eval.perturb.ROBUSTNESS_SUITE`` under none and each of ``perturbations``
    (default ``args.robustness_set``), every condition from the same starts."""
    from envs.eval import records, with_starts
    from envs.eval.perturb import Perturbation, robustness_runs, robustness_table
    from cfg.files import write_text
    from envs.eval.report import write_json

    runs = with_starts(robustness_runs(states(args)), args.starts)
    recs = []
    perturbations = args.robustness_set if perturbations is None else perturbations
    for perturbation in (Perturbation(), *perturbations):  # written after each condition: a long
        for trace in traces(args, policy, task_cfg, iteration, runs, perturbation):  # table is never all lost
            recs += records(trace, extra={"perturbation": perturbation.name})
        table = robustness_table(recs)
        os.makedirs(out_dir, exist_ok=True)
        write_json(recs, os.path.join(out_dir, "robustness.json"))
        write_text(os.path.join(out_dir, "robustness.md"), table)
    print(table)
    print(f"wrote {out_dir}/robustness.json ({len(recs)} records) and robustness.md")
    return recs


def controller_policy(args, controller, policy, task_cfg, iteration: int):
    """(task config, iteration, policy_for(env)) of one ``--compare`` controller (``envs.eval.compare``)."""
    from deploy.baselines.arm_ik import ArmIk
    from deploy.baselines.wbik import WholeBodyIk
    from envs.eval.baselines import ControllerPolicy

    if controller.name == "policy":
        return task_cfg, iteration, lambda env: policy
    if controller.name == "wbik":
        return task_cfg, iteration, lambda env: ControllerPolicy(env, WholeBodyIk)
    legs_task, legs_iteration, _ = checkpoint_info(args.legs)
    legs_dir = os.path.dirname(os.path.abspath(args.legs))
    trained = load_config(legs_task, legs_dir, [], args.legs)
    if not trained.env.actions.hold_arm:
        sys.exit(f"error: --legs {args.legs} (task {legs_task}) was not trained with env.actions.hold_arm: "
                 "the decoupled baseline needs a legs-only policy (e.g. the task anymal_d_arm_walk_cpu)")
    legs_cfg = load_config(legs_task, legs_dir, ["env.actions.hold_arm=false"], args.legs)  # the arm IK moves it
    legs, _, _ = load_policy(args, legs_task, legs_cfg, args.legs, args.device)
    print(f"decoupled baseline: legs {args.legs} (task {legs_task}, iteration {legs_iteration}) + DLS arm IK")
    return legs_cfg, legs_iteration, lambda env: ControllerPolicy(env, ArmIk, legs=legs)


def compare(args, policy, task_cfg, iteration: int, out_dir: str) -> list[dict]:
    """``--compare``: every controller on the same runs and starts (those of the states it supports; the
    policy's walking runs only if its task commands base velocities); ``comparison.md`` / ``metrics.json``
    are written after each controller."""
    from cfg.files import write_text
    from envs.eval import markdown_tables, records, with_starts
    from envs.eval.compare import CONTROLLERS, comparison_table
    from envs.eval.report import write_json

    runs = with_starts(eval_runs(args), args.starts)
    recs = kept_records(out_dir, runs, args.controllers)
    for controller in args.controllers:
        allowed = set(controller.states)
        if controller.name == "policy" and not commands_base_velocity(task_cfg):
            allowed.discard("walking")  # a standing policy is not asked to walk
        batch = [r for r in runs if r.state in allowed]
        if not batch:
            print(f"{controller.name}: no run of {states(args)} fits it (it runs {sorted(allowed)}); skipped")
            continue
        cfg_c, iteration_c, policy_for = controller_policy(args, controller, policy, task_cfg, iteration)
        print(f"controller {controller.name}: {controller.label}")
        for trace in traces(args, None, cfg_c, iteration_c, batch, args.perturbation, policy_for=policy_for):
            recs += records(trace, extra={"controller": controller.name, "perturbation": args.perturbation.name})
        present = [c for c in CONTROLLERS.values() if any(r["controller"] == c.name for r in recs)]
        table = comparison_table(recs, present)
        per = "\n".join(f"### {c.name}\n\n" + markdown_tables([r for r in recs if r["controller"] == c.name])
                         for c in present)
        os.makedirs(out_dir, exist_ok=True)
        write_json(recs, os.path.join(out_dir, "metrics.json"))
        write_text(os.path.join(out_dir, "comparison.md"), table)
        write_text(os.path.join(out_dir, "tables.md"), table + "\n" + per)
    print(table)
    print(f"wrote {out_dir}/comparison.md, tables.md and metrics.json ({len(recs)} records)")
    return recs


def evaluate_targets(args, policy, runner, task_cfg, iteration: int, out_dir: str) -> str:
    """``--targets``: the target suites (standing and walking when the task walks), the robustness table, the
    student (``--student``) on the same runs and starts (and, with the robustness table, under the targets'
    perturbations: ``envs.eval.targets.TARGET_PERTURBATIONS``), the deploy loop (the student's ONNX, else the
    policy's: the deployment artefact) at 400 Hz and 1 kHz Newton on the lines at 0.05 m/s; then ``targets.md``
    (``envs.eval.targets``). Each step writes its own files as it ends, so a long evaluation is never all lost."""
    from cfg.files import write_text
    from deploy.sim_loop import Physics, sim_to_sim
    from envs.eval.perturb import parse
    from envs.eval.targets import TARGET_PERTURBATIONS, Evidence, targets_table
    from robots import ROBOTS

    walks = commands_base_velocity(task_cfg)
    args.eval = args.eval or ",".join(s for s in TARGET_SUITES.split(",") if walks or s not in WALKING_SUITES)
    args.states = args.states or ("standing,walking" if walks else "standing")
    recs = evaluate(args, policy, task_cfg, iteration, out_dir)
    robust = robustness(args, policy, task_cfg, iteration, out_dir) if args.run_robustness else []
    student, s_robust, deployed = [], [], runner
    if args.student:
        s_task = checkpoint_info(args.student)[0]
        same_starts = [f"env.sim.seed={task_cfg.env.sim.seed}"]  # the evaluation's starts are drawn from it
        s_cfg = load_config(s_task or args.task, os.path.dirname(os.path.abspath(args.student)), same_starts,
                            args.student)
        s_policy, deployed, s_iteration = load_policy(args, s_task, s_cfg, args.student, args.device)
        print(f"student: {args.student} (task {s_task}, {iteration_text(deployed, s_iteration)})")
        student = evaluate(args, s_policy, s_cfg, s_iteration, os.path.join(out_dir, "student"))
        if args.run_robustness:  # the push and latency targets hold for the deployed policy too
            s_robust = robustness(args, s_policy, s_cfg, s_iteration, os.path.join(out_dir, "student"),
                                  [parse(spec) for spec in TARGET_PERTURBATIONS])
    deploy_dir = os.path.join(out_dir, "deploy")
    onnx = deployed.export(deploy_dir, ["onnx"])["onnx"]  # the evaluated checkpoint's, not a run's latest export
    starts = min(args.starts, DEFAULT_DEPLOY_STARTS)  # it steps one MuJoCo model at a time
    print(f"deploy loop: {onnx} at 400 Hz and 1 kHz Newton, the lines at 0.05 m/s, {starts} starts each")
    results = sim_to_sim(onnx, ["linear"], (Physics(), Physics(timestep=0.001)), out_dir=deploy_dir, max_runs=3,
                         max_duration=args.max_duration, starts=starts)
    table = targets_table(Evidence(recs, robust, results, student, s_robust,
                                   nominal_height=ROBOTS[task_cfg.env.robot.name].nominal_base_height))
    write_text(os.path.join(out_dir, "targets.md"), table)
    print(table)
    print(f"wrote {out_dir}/targets.md")
    return table


def kept_records(out_dir: str, runs, controllers) -> list[dict]:
    """The records of ``out_dir/metrics.json`` of the controllers not run now, if they were run on these runs
    and starts (so one controller can be (re-)run into an existing comparison); else none."""
    import json

    path = os.path.join(out_dir, "metrics.json")
    if not os.path.isfile(path):
        return []
    key = lambda r: (r["suite"], r["state"], r["speed"], r["name"], r["start"])  # noqa: E731
    wanted = {(r.suite, r.state, r.speed, r.name, r.start) for r in runs}
    names = {c.name for c in controllers}
    old = [r for r in json.load(open(path)) if r.get("controller") not in names]
    if not old or any(key(r) not in wanted for r in old):
        return []
    print(f"kept {len(old)} records of {sorted({r['controller'] for r in old})} from {path} (the same runs and starts)")
    return old


def commands_base_velocity(task_cfg) -> bool:
    """Whether the task trains on base-velocity commands (else it is a standing policy)."""
    bv = task_cfg.env.commands.base_velocity
    return any(lo != 0.0 or hi != 0.0 for lo, hi in (bv.lin_vel_x, bv.lin_vel_y, bv.ang_vel_z))


def states(args) -> list[str]:
    return [s for s in (args.states or ("standing,walking" if args.compare else "standing")).split(",") if s]


def eval_runs(args):
    """The runs of ``--eval``, ``--path`` and ``--states`` (a clear error for unknown names or bad files)."""
    from deploy.trajectories import load_path
    from envs.eval import SUITES, build_runs

    from envs.eval.compare import DEFAULT_SUITES

    default = "" if args.path else DEFAULT_SUITES if args.compare else "linear,circle,semicircle"
    suites = list(SUITES) if args.eval == "all" else [s for s in (args.eval or default).split(",") if s]
    try:
        paths = [load_path(f) for f in args.path]
        return build_runs(suites, states(args), paths)
    except (ValueError, OSError) as err:
        sys.exit(f"error: {err}")


def check_args(args) -> None:
    """Validate the options that need no policy (a clear error before anything loads): files, device, starts
    and perturbations; decide whether the robustness table runs."""
    from envs.eval.perturb import STANDARD, parse

    for flag, path in (("--onnx", args.onnx), ("--checkpoint", args.checkpoint)):
        if path and not os.path.isfile(path):
            raise FileNotFoundError(f"{flag} {path}: no such file")
    if args.starts is None:
        args.starts = DEFAULT_DEPLOY_STARTS if args.onnx else DEFAULT_STARTS
    if not args.onnx:
        from multicritic_ppo import check_device

        check_device(args.device)
    if args.starts < 1:
        sys.exit(f"error: --starts must be >= 1, got {args.starts}")
    specs = STANDARD if args.robustness in (None, "standard") else [s for s in args.robustness.split(";") if s]
    try:
        args.perturbation = parse(args.perturb or "")
        args.robustness_set = [parse(s) for s in specs]
    except ValueError as err:
        sys.exit(f"error: {err}")
    if args.robustness is not None and args.no_robustness:
        sys.exit("error: --robustness and --no-robustness contradict each other")
    if args.robustness is not None and not [p for p in args.robustness_set if p.values]:
        sys.exit(f"error: --robustness '{args.robustness}' names no perturbation; e.g. --robustness "
                 "'push=0.5,every=3;latency=1' (the unperturbed baseline is always run)")
    if args.compare:
        from envs.eval.compare import parse as parse_controllers

        try:
            args.controllers = parse_controllers(args.compare)
        except ValueError as err:
            sys.exit(f"error: {err}")
        if args.onnx or args.robustness or args.video or args.viewer or args.export:
            sys.exit("error: --compare runs in the env on its own: leave out --onnx, --robustness, --video, "
                     "--viewer and --export")
        args.legs = args.legs or DEFAULT_LEGS
        if "decoupled" in args.compare.split(",") and not os.path.isfile(args.legs):
            raise FileNotFoundError(f"--legs {args.legs}: no such file (the decoupled baseline's legs policy)")
    plain = not (args.eval or args.path or args.perturb or args.export or args.video or args.viewer or args.onnx
                 or args.compare)
    args.run_targets = not args.no_targets and (args.targets or (plain and args.robustness is None))
    if args.targets and args.no_targets:
        sys.exit("error: --targets and --no-targets contradict each other")
    if args.targets and (args.onnx or args.compare or args.perturb or args.export or args.video or args.viewer):
        sys.exit("error: --targets evaluates in the env unperturbed: leave out --onnx, --compare, --perturb, --export, "
                 "--video and --viewer (--eval / --path / --states / --starts choose its runs)")
    args.run_robustness = not args.no_robustness and (args.robustness is not None or plain or args.run_targets)
    if args.student and os.path.isdir(args.student):
        from multicritic_ppo.runs import latest_checkpoint

        args.student = latest_checkpoint(args.student)  # a student's run folder: its latest checkpoint
    if args.student and not os.path.isfile(args.student):
        raise FileNotFoundError(f"--student {args.student}: no such file or run folder")
    if args.student and not args.run_targets:
        sys.exit("error: --student is evaluated by --targets")
    if (args.run_targets and not args.student and not (args.run or args.checkpoint) and os.path.isfile(DEFAULT_STUDENT)
            and checkpoint_info(DEFAULT_STUDENT)[0] == checkpoint_info(DEFAULT_CHECKPOINT)[0]):
        args.student = DEFAULT_STUDENT  # the shipped student of the shipped policy's task
    if args.controller and not args.onnx:
        sys.exit("error: --controller picks what the --onnx deployment loop runs; in the env use --compare")
    if args.onnx and (args.perturb or args.robustness):
        sys.exit("error: --perturb and --robustness evaluate in the env (--run / --checkpoint), not the --onnx loop")


def main(argv=None) -> None:
    args = parse_args(argv)
    check_args(args)
    if args.onnx:
        from deploy.sim_loop import main_from_play

        args.out = args.out or os.path.join(os.path.dirname(os.path.abspath(args.onnx)), "eval")
        return main_from_play(args)
    checkpoint, task, task_cfg, (policy, runner, iteration) = load_checkpoint(args)
    print(f"policy: {checkpoint} (task {task}, {iteration_text(runner, iteration)})")
    for perturbation in (args.perturbation, *(args.robustness_set if args.run_robustness else [])):
        eval_env_cfg(task_cfg, 1, perturbation)  # every condition fits the task before any of them runs
    base = os.path.dirname(os.path.abspath(checkpoint))
    if args.compare:
        return compare(args, policy, task_cfg, iteration, args.out or os.path.join(base, "eval_compare"))
    if args.export:
        paths = runner.export(os.path.join(args.out or base, "exports"), args.export.split(","))
        print("exported (checked against torch): " + ", ".join(paths.values()))
    if args.viewer:
        from envs.eval.render import view

        return view(make_env(task_cfg, 1, args.device, iteration), policy)
    if args.run_targets:
        return evaluate_targets(args, policy, runner, task_cfg, iteration, args.out or os.path.join(base, "eval"))
    if args.eval or args.path or args.video or args.perturb or not (args.export or args.robustness):
        # a perturbed evaluation gets its own folder, beside (not over) the unperturbed one
        default = f"eval_{args.perturbation.name.replace(',', '_')}" if args.perturbation.values else "eval"
        out_dir = args.out or os.path.join(base, default)
        video_cb = None
        if args.video:
            from envs.eval.render import VideoRecorder

            video_cb = lambda env: VideoRecorder(env, args.video)  # noqa: E731
        evaluate(args, policy, task_cfg, iteration, out_dir, video_cb)
        if args.video:
            print(f"wrote {args.video}")
    if args.run_robustness:
        robustness(args, policy, task_cfg, iteration, args.out or os.path.join(base, "eval"))


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
