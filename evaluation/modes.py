"""The evaluation modes of ``play.py``, one function each, on a loaded checkpoint (``evaluation.loading``) and
the resolved options (``evaluation.options``); each writes its files into the folder it is given, atomically,
as it goes (a long evaluation is never all lost).

    suites       the suites (``--eval``, ``--path``, ``--states``) from ``--starts`` starts, under ``--perturb``:
                 metrics.json, tables.md and a plot per run (``envs.eval.report``)
    video        the same, with an mp4 of the first batch's env 0 (``envs.eval.render``)
    robustness   the robustness table (``envs.eval.perturb``): robustness.json / robustness.md
    compare      the controllers side by side (``envs.eval.compare``): comparison.md, tables.md, metrics.json
    targets      the walk-and-reach targets (``envs.eval.targets``): the suites, the robustness table, the
                 student, the deploy loop, targets.md
    deploy_loop  the torch-free deploy loop's sim-to-sim check of an ONNX (``deploy.sim_loop``)
    export       ONNX / TorchScript of the policy, checked against torch
    viewer       MuJoCo's viewer
"""

from __future__ import annotations

import os
import sys
from dataclasses import replace

from cfg.files import write_text
from deploy.suites import SUITES, build_runs, duration_batches, with_starts
from deploy.trajectories import load_path
from envs.eval import markdown_tables, records, rollout, write_outputs
from envs.eval.compare import DEFAULT_SUITES as COMPARE_SUITES
from envs.eval.perturb import Perturbation, parse, robustness_runs, robustness_table
from envs.eval.report import conditions_line, write_json

from .environment import Ground, commands_base_velocity, make_env
from .loading import Loaded, check_legs, checkpoint_info, load
from .options import DEFAULT_DEPLOY_STARTS, DEFAULT_SUITES, Options

TARGET_SUITES = "linear,circle,semicircle,workspace_sweep,rotation,chicken_head"  # what envs.eval.targets reads
ROUGH_SUITES = "linear,circle"  # its rough-terrain rows: walking, on the hardest level


def eval_runs(opts: Options) -> list:
    """The runs of ``--eval``, ``--path`` and ``--states`` (a clear error for unknown names or bad files)."""
    default = "" if opts.paths else COMPARE_SUITES if opts.controllers else DEFAULT_SUITES
    names = list(SUITES) if opts.suites == "all" else [s for s in (opts.suites or default).split(",") if s]
    try:
        return build_runs(names, opts.state_names(), [load_path(f) for f in opts.paths])
    except (ValueError, OSError) as err:
        sys.exit(f"error: {err}")


def warn_unreachable(task_cfg, paths) -> list[str]:
    """A warning (printed and returned) for each own path that leaves the ball the task's EE goals are drawn
    from (``env.commands.ee.sphere_radius`` around the shoulder; T taken at the torso, where it is at the nominal
    height): the policy was never asked to go there, and its errors there say little about its tracking."""
    import mujoco
    import numpy as np

    from robots import ROBOTS

    robot = ROBOTS[task_cfg.env.robot.name]
    shoulder = mujoco.MjModel.from_xml_path(robot.xml_path).site(robot.shoulder_site).pos
    radius = task_cfg.env.commands.ee.sphere_radius
    out = []
    for path in paths:
        far = float(np.linalg.norm(path.points - shoulder, axis=-1).max())
        if far > radius:
            out.append(f"warning: path '{path.name}' goes {far:.2f} m from the shoulder, outside the ball of "
                       f"radius {radius:g} m the task's EE goals come from: the policy never trained there")
            print(out[-1])
    return out


def traces(opts: Options, policy, task_cfg, iteration: int, runs, perturbation, video_cb=None, policy_for=None):
    """The rollout traces of ``runs`` (batches of one gait and similar durations, ``duration_batches``) under
    ``perturbation``; ``policy_for(env)``, if given, makes the policy of each batch's env (a controller that
    reads the env's state)."""
    batches = [b for gait in sorted({r.gait for r in runs}, key=str)
               for b in duration_batches([r for r in runs if r.gait == gait])]
    for batch in batches:
        env = make_env(task_cfg, len(batch), opts.device, iteration, perturbation, opts.ground)
        gait = batch[0].gait or f"{task_cfg.env.commands.gait.gait}, the task's"
        print(f"evaluating {len(batch) // opts.starts} runs x {opts.starts} starts (gait {gait}, perturbation "
              f"{perturbation.name}, ground {opts.ground.name(task_cfg)}) for up to {batch[0].total_duration:.0f} s")
        yield rollout(env, policy_for(env) if policy_for else policy, batch, opts.max_duration,
                      progress=opts.progress, on_step=video_cb(env) if video_cb else None, seed=task_cfg.env.sim.seed)
        video_cb = None  # the video shows the first batch only


def conditions(opts: Options, task_cfg, perturbation, policy: str) -> dict:
    """What every record of a rollout carries about what ran and how: the policy (checkpoint, task and
    iteration, or a baseline's name), the perturbation and the ground."""
    return {"policy": policy, "perturbation": perturbation.name, "terrain": opts.ground.name(task_cfg)}


def suites(opts: Options, loaded: Loaded, out_dir: str, video_cb=None) -> list[dict]:
    """The suites' records, written to ``out_dir`` after each batch (``envs.eval.write_outputs``)."""
    warn_unreachable(loaded.cfg, [load_path(f) for f in opts.paths])
    runs = with_starts(eval_runs(opts), opts.starts)
    recs = None
    for trace in traces(opts, loaded.policy, loaded.cfg, loaded.iteration, runs, opts.perturbation, video_cb):
        recs = write_outputs(trace, out_dir, recs, extra=conditions(opts, loaded.cfg, opts.perturbation,
                                                                    loaded.describe()))
    print(open(os.path.join(out_dir, "tables.md")).read())
    print(f"wrote {out_dir}/metrics.json ({len(recs)} records), tables.md and {len(runs) // opts.starts} plots")
    return recs


def video(opts: Options, loaded: Loaded, out_dir: str) -> list[dict]:
    """``suites`` with an mp4 (``opts.video``) of the first batch's env 0."""
    from envs.eval.render import VideoRecorder

    recs = suites(opts, loaded, out_dir, lambda env: VideoRecorder(env, opts.video))
    print(f"wrote {opts.video}")
    return recs


def robustness(opts: Options, loaded: Loaded, out_dir: str, perturbations=None) -> list[dict]:
    """The robustness table: ``envs.eval.perturb.ROBUSTNESS_SUITE`` under none and each of ``perturbations``
    (default ``opts.robustness_set``), every condition from the same starts; written after each condition."""
    runs = with_starts(robustness_runs(opts.state_names()), opts.starts)
    recs = []
    perturbations = opts.robustness_set if perturbations is None else perturbations
    for perturbation in (Perturbation(), *perturbations):
        for trace in traces(opts, loaded.policy, loaded.cfg, loaded.iteration, runs, perturbation):
            recs += records(trace, extra=conditions(opts, loaded.cfg, perturbation, loaded.describe()))
        table = conditions_line(recs, perturbation=False) + robustness_table(recs)
        os.makedirs(out_dir, exist_ok=True)
        write_json(recs, os.path.join(out_dir, "robustness.json"))
        write_text(os.path.join(out_dir, "robustness.md"), table)
    print(table)
    print(f"wrote {out_dir}/robustness.json ({len(recs)} records) and robustness.md")
    return recs


def controller_policy(opts: Options, controller, loaded: Loaded):
    """(task config, iteration, policy_for(env)) of one ``--compare`` controller (``envs.eval.compare``)."""
    from deploy.baselines.arm_ik import ArmIk
    from deploy.baselines.wbik import WholeBodyIk
    from envs.eval.baselines import ControllerPolicy

    if controller.name == "policy":
        return loaded.cfg, loaded.iteration, lambda env: loaded.policy
    if controller.name == "wbik":
        return loaded.cfg, loaded.iteration, lambda env: ControllerPolicy(env, WholeBodyIk)
    legs_task, legs_iteration = check_legs(opts.legs)
    legs = load(opts.legs, legs_task, ["env.actions.hold_arm=false"], opts.device,  # the arm IK moves the arm
                opts.allow_task_mismatch)
    print(f"decoupled baseline: legs {opts.legs} (task {legs_task}, iteration {legs_iteration}) + DLS arm IK")
    return legs.cfg, legs_iteration, lambda env: ControllerPolicy(env, ArmIk, legs=legs.policy)


def compare(opts: Options, loaded: Loaded, out_dir: str) -> list[dict]:
    """``--compare``: every controller on the same runs and starts (those of the states it supports; the
    policy's walking runs only if its task commands base velocities); ``comparison.md`` / ``metrics.json``
    are written after each controller."""
    from envs.eval.compare import CONTROLLERS, comparison_table

    runs = with_starts(eval_runs(opts), opts.starts)
    recs = []  # only what this call measures: a comparison never mixes in another call's records
    for controller in opts.controllers:
        allowed = set(controller.states)
        if controller.name == "policy" and not commands_base_velocity(loaded.cfg):
            allowed.discard("walking")  # a standing policy is not asked to walk
        batch = [r for r in runs if r.state in allowed]
        if not batch:
            print(f"{controller.name}: no run of {opts.state_names()} fits it (it runs {sorted(allowed)}); skipped")
            continue
        cfg_c, iteration_c, policy_for = controller_policy(opts, controller, loaded)
        source = {"policy": loaded.describe(), "decoupled": f"{controller.label} (legs {opts.legs})"}.get(
            controller.name, controller.label)
        print(f"controller {controller.name}: {controller.label}")
        for trace in traces(opts, None, cfg_c, iteration_c, batch, opts.perturbation, policy_for=policy_for):
            recs += records(trace, extra={"controller": controller.name,
                                          **conditions(opts, cfg_c, opts.perturbation, source)})
        present = [c for c in CONTROLLERS.values() if any(r["controller"] == c.name for r in recs)]
        table = conditions_line(recs) + comparison_table(recs, present)
        per = "\n".join(f"### {c.name}\n\n" + markdown_tables([r for r in recs if r["controller"] == c.name])
                        for c in present)
        os.makedirs(out_dir, exist_ok=True)
        write_json(recs, os.path.join(out_dir, "metrics.json"))
        write_text(os.path.join(out_dir, "comparison.md"), table)
        write_text(os.path.join(out_dir, "tables.md"), table + "\n" + per)
    print(table)
    print(f"wrote {out_dir}/comparison.md, tables.md and metrics.json ({len(recs)} records)")
    return recs


def targets(opts: Options, loaded: Loaded, out_dir: str) -> str:
    """``--targets``: the target suites (standing and walking when the task walks; the walking lines and circles
    also on the hardest level of the task's rough terrain), the robustness table, the
    student (``--student``) on the same runs and starts (and, with the robustness table, under the targets'
    perturbations: ``envs.eval.targets.TARGET_PERTURBATIONS``), the deploy loop (the student's ONNX, else the
    policy's: the deployment artefact) at 400 Hz and 1 kHz Newton on the lines at 0.05 m/s; then ``targets.md``
    (``envs.eval.targets``). Each step writes its own files as it ends, so a long evaluation is never all lost."""
    from deploy.sim_loop import Physics, sim_to_sim
    from envs.eval.targets import TARGET_PERTURBATIONS, Evidence, targets_table
    from robots import ROBOTS

    walks = commands_base_velocity(loaded.cfg)
    opts = replace(opts, suites=opts.suites or ",".join(
        s for s in TARGET_SUITES.split(",") if walks or SUITES[s].states != ("walking",)),  # walking-only suites
        states=opts.states or ("standing,walking" if walks else "standing"))
    recs = suites(opts, loaded, out_dir)
    rough = suites(replace(opts, suites=ROUGH_SUITES, states="walking", paths=(), ground=Ground("rough")), loaded,
                   os.path.join(out_dir, "rough")) if "walking" in opts.state_names() else []
    robust = robustness(opts, loaded, out_dir) if opts.run_robustness else []
    student, s_robust, deployed = [], [], loaded.runner
    if opts.student:
        same_starts = [f"env.sim.seed={loaded.cfg.env.sim.seed}"]  # the evaluation's starts are drawn from it
        s_loaded = load(opts.student, checkpoint_info(opts.student)[0] or opts.task, same_starts, opts.device,
                        opts.allow_task_mismatch)
        deployed = s_loaded.runner
        print(f"student: {s_loaded.describe()}")
        student = suites(opts, s_loaded, os.path.join(out_dir, "student"))
        if opts.run_robustness:  # the push and latency targets hold for the deployed policy too
            s_robust = robustness(opts, s_loaded, os.path.join(out_dir, "student"),
                                  [parse(spec) for spec in TARGET_PERTURBATIONS])
    deploy_dir = os.path.join(out_dir, "deploy")
    onnx = deployed.export(deploy_dir, ["onnx"])["onnx"]  # the evaluated checkpoint's, not a run's latest export
    starts = min(opts.starts, DEFAULT_DEPLOY_STARTS)  # it steps one MuJoCo model at a time
    print(f"deploy loop: {onnx} at 400 Hz and 1 kHz Newton, the lines at 0.05 m/s, {starts} starts each")
    results = sim_to_sim(onnx, ["linear"], (Physics(), Physics(timestep=0.001)), out_dir=deploy_dir, max_runs=3,
                         max_duration=opts.max_duration, starts=starts)
    table = conditions_line(recs + student) + targets_table(Evidence(
        recs, robust, results, student, s_robust, rough=rough,
        nominal_height=ROBOTS[loaded.cfg.env.robot.name].nominal_base_height))
    write_text(os.path.join(out_dir, "targets.md"), table)
    print(table)
    print(f"wrote {out_dir}/targets.md")
    return table


def deploy_loop(opts: Options, out_dir: str) -> dict[str, list[dict]]:
    """``--onnx``: the deployment loop at the training physics, at the paper's 400 Hz Newton and at
    ``--timestep`` / ``--solver`` (default 1 kHz Newton): the sim-to-sim check, of ``--controller``, on
    ``--terrain`` (rough: every tile at ``--terrain-level`` of the card's terrain, default its hardest)."""
    from deploy.controller import Card
    from deploy.sim_loop import Physics, sim_to_sim

    paths = [load_path(f) for f in opts.paths]
    names = [s for s in (opts.suites or ("" if paths else "linear")).split(",") if s]
    others = (Physics(), Physics(timestep=opts.timestep, solver=opts.solver))
    level = None
    if opts.ground.type == "rough":
        levels = Card.from_file(opts.onnx).env.get("terrain", {}).get("num_levels", 5)
        level = levels - 1 if opts.ground.level is None else opts.ground.level
    try:
        return sim_to_sim(opts.onnx, names, others, out_dir, max_duration=opts.max_duration, paths=paths,
                          starts=opts.starts, controller=opts.controller, level=level)
    except ValueError as err:  # a level the policy's terrain does not have
        sys.exit(f"error: {err}")


def export(loaded: Loaded, out_dir: str, formats) -> dict[str, str]:
    """The policy in ``formats`` (onnx, jit) in ``out_dir``, each checked against torch."""
    paths = loaded.runner.export(out_dir, list(formats))
    print("exported (checked against torch): " + ", ".join(paths.values()))
    return paths


def viewer(opts: Options, loaded: Loaded) -> None:
    """MuJoCo's passive viewer on one env while the policy runs (a message where there is no display)."""
    from envs.eval.render import view

    view(make_env(loaded.cfg, 1, opts.device, loaded.iteration), loaded.policy)
