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

Evaluation runs every run of the suites (``deploy.suites``) from ``--starts`` random initial states
(32 by default; one env each, batched) on flat ground without randomization, with the command frame the
policy was trained with at its iteration, and counts falls by one fixed definition (``deploy.fall``);
results go to ``--out`` (default ``<run>/eval``): ``metrics.json`` (a record per run and start),
``tables.md`` (mean ± std over starts, falls/starts, torso height) and one PNG per run (start 0).
``--perturb`` runs them under a perturbation (``envs.eval.perturb``; default output ``<run>/eval_<perturbation>``,
e.g. ``eval_push=0.5_every=3``); ``--robustness`` (on by default when no
suite, path, perturbation, export or video is asked for, and with ``--targets``) writes ``robustness.md`` / ``robustness.json``: the
lines at 0.1 m/s under each perturbation of a standard set and unperturbed, from the same starts.
``--targets`` (on in a plain ``play.py``: none of ``--eval`` / ``--path`` / ``--perturb`` / ``--export`` / ``--video``
/ ``--viewer`` / ``--onnx`` / ``--compare`` / ``--terrain`` / ``--robustness`` asked for) runs the walk-and-reach
targets' suites, the robustness table, the student (``--student``) on the same runs and starts and the deploy
loop at 400 Hz and 1 kHz, and writes ``targets.md``
(``envs.eval.targets``); ``--robustness`` alone runs the robustness table only.
``--compare`` runs controllers side by side (``envs.eval.compare``: the policy, the decoupled baseline -- the
legs-only policy of ``--legs`` with the DLS arm IK -- and the whole-body IK) on the same suites (default
linear, circle, workspace sweep; standing and walking) and starts, and writes the Table-3-shaped
``comparison.md`` with the paper's numbers beside ours (default output ``<run>/eval_compare``).

This file parses the command line and dispatches; the ``evaluation`` package does the work (``loading``,
``environment``, ``options``, one function per mode in ``modes``).
"""

from __future__ import annotations

import argparse
import os

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; must be set before MuJoCo is imported

from evaluation.modes import TARGET_SUITES  # noqa: E402
from evaluation.options import DEFAULT_DEPLOY_STARTS, DEFAULT_STARTS  # noqa: E402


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
    p.add_argument("--terrain", choices=["plane", "rough"],
                   help="the ground of the env suites, --robustness and --compare (default plane): rough is the task's "
                        "terrain with every tile at --terrain-level")
    p.add_argument("--terrain-level", type=int, metavar="L",
                   help="--terrain rough: the level (default the hardest, env.terrain.num_levels - 1)")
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
    p.add_argument("--out", help="output folder (default: <run>/eval; with --onnx: <onnx folder>/eval); one that "
                   "holds files is refused unless --overwrite")
    p.add_argument("--overwrite", action="store_true",
                   help="an output folder that holds files is set aside (kept as <folder>.replaced-<time>) and "
                        "written anew")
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


def main(argv=None) -> None:
    """Parse, check and dispatch to the modes of ``evaluation.modes``."""
    from evaluation import modes
    from evaluation.environment import check_perturbations
    from evaluation.loading import load, resolve_checkpoint
    from evaluation.options import output_dir, planned_outputs, prepare_outputs, resolve

    opts = resolve(parse_args(argv))
    if opts.onnx:
        out = output_dir(opts, os.path.dirname(os.path.abspath(opts.onnx)), "deploy")
        prepare_outputs(opts, [out])
        return modes.deploy_loop(opts, out)
    loaded = load(resolve_checkpoint(opts.run, opts.checkpoint), opts.task, opts.overrides, opts.device,
                  opts.allow_task_mismatch)
    print(f"policy: {loaded.describe()}")
    check_perturbations(loaded.cfg, (opts.perturbation, *(opts.robustness_set if opts.run_robustness else ())),
                        opts.ground)
    out = planned_outputs(opts, loaded.folder)
    prepare_outputs(opts, out.values(), (out["export"], loaded.runner.completed_iterations, loaded.task)
                    if "export" in out else None)
    if opts.controllers:
        return modes.compare(opts, loaded, out["compare"])
    if opts.export:
        modes.export(loaded, out["export"], opts.export)
    if opts.viewer:
        return modes.viewer(opts, loaded)
    if opts.run_targets:
        return modes.targets(opts, loaded, out["targets"])
    if opts.run_suites:
        (modes.video if opts.video else modes.suites)(opts, loaded, out["suites"])
    if opts.run_robustness:
        modes.robustness(opts, loaded, out["robustness"])


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
