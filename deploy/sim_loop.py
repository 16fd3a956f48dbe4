"""A plain MuJoCo loop around the ONNX controller, as a robot's onboard computer would run it, and a
sim-to-sim check: the same runs at the policy's training physics (read from the ONNX card), at the paper's
400 Hz Newton and at another setting (default 1 kHz Newton), with the paper's metrics for each and the change
of the mean dr and dtheta against the training physics (the sim-to-sim check: within 20 %). numpy + mujoco +
onnxruntime only.

    python play.py --onnx exports/policy.onnx --eval linear,circle [--timestep 0.001 --solver cg]
    python play.py --onnx legs.onnx --controller decoupled     # a baseline (deploy.baselines.loop)

Each run starts from random start k (``initial_state``: the training reset distribution, the default pose
with U(+-init_joint_noise) joint offsets and a U(+-init_yaw_range) heading, drawn by numpy from (seed, k), so
every physics setting of a sim-to-sim check starts alike; not the env suites' torch draws), on flat ground.
The runs are the path suites' (``deploy.suites``, standing); the EE follows the approach (6 s), settle (1 s) and
the path at the run's speed, commanded by the env rollout's commander (``deploy.commander``), and the record
holds the env rollout's metrics (``deploy.metrics``) and torso height over the same scored steps. A run ends
early (and is counted as a fall, during the approach or not) at the evaluation's fall (``deploy.fall``).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass

import mujoco
import numpy as np

import robots
from cfg.files import write_text
from robots.spec import SOLVERS, apply_physics, physics_timestep, robot_spec

from . import trajectories as tr
from .commander import Commander, Frames
from .controller import Card, Controller
from .ground import SPAWN_CLEARANCE, SPAWN_XY_JITTER, Ground, add_to_spec, from_settings
from .metrics import tracking_metrics
from .suites import Run, build_runs, path_suites, with_starts


@dataclass(frozen=True)
class Physics:
    """A physics setting of the deploy loop; None: the MJCF's (the paper's 400 Hz Newton, 100 iterations)."""

    timestep: float = 0.0025  # [s]
    solver: str = "newton"  # newton | cg | pgs
    iterations: int | None = None
    tolerance: float | None = None

    @property
    def label(self) -> str:
        extra = "".join(f" {k} {v:g}" for k, v in (("it", self.iterations), ("tol", self.tolerance)) if v is not None)
        return f"{1 / self.timestep:.0f} Hz {self.solver}{extra}"

    @staticmethod
    def trained(sim: dict, robot) -> "Physics":
        """The physics a policy was trained with: its card's ``env.sim`` over the robot's MJCF."""
        mjcf_solver = mujoco.MjModel.from_xml_path(robot.xml_path).opt.solver
        solver = sim.get("solver") or next(k for k, v in SOLVERS.items() if v == mjcf_solver)
        return Physics(physics_timestep(robot, sim.get("timestep")), solver, sim.get("iterations"), sim.get("tolerance"))


def build_model(robot, physics: Physics, robot_cfg: dict, ground: Ground | None = None) -> mujoco.MjModel:
    """The robot as trained (``robot_cfg``: the card's ``env.robot``) under another ``physics``, on ``ground``
    (default the plane)."""
    spec = robot_spec(robot, robot_cfg["fixed_base"], robot_cfg["fixed_base_height"],
                      robot_cfg.get("arm_gravity_compensation", 0.0))
    if ground is not None:
        add_to_spec(spec, ground)
    model = spec.compile()
    apply_physics(model, physics.timestep, physics.solver, physics.iterations, physics.tolerance)
    return model


def initial_state(model: mujoco.MjModel, robot, robot_cfg: dict, seed: int, start: int,
                  ground: Ground | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(qpos, ctrl) of random start ``start``: default joints + U(+-init_joint_noise) (clipped to the joint
    limits), base at the spawn height with a U(+-init_yaw_range) heading; on rough ``ground`` on a random tile of
    its middle row (an evaluation ground, ``envs.mdp.curriculum``) within U(+-SPAWN_XY_JITTER) of its centre,
    dropped from SPAWN_CLEARANCE above the spawn height."""
    rng = np.random.default_rng([seed, start])
    default = robot.default_pose(robot_cfg.get("default_arm_pos"))
    noise = robot_cfg.get("init_joint_noise", 0.0)
    joints = default + rng.uniform(-noise, noise, len(default))
    lo, hi = model.jnt_range[model.actuator_trnid[:, 0]].T
    joints = np.clip(joints, lo, hi)
    if robot_cfg["fixed_base"]:
        return joints, joints
    yaw = rng.uniform(-robot_cfg.get("init_yaw_range", 0.0), robot_cfg.get("init_yaw_range", 0.0))
    xy, z = np.zeros(2), robot.spawn_base_height
    if ground is not None and ground.heights is not None:  # drawn after the plane's draws: those stay as they were
        levels, tiles = ground.tile_centers.shape[:2]
        xy = ground.tile_centers[levels // 2, rng.integers(tiles), :2] + rng.uniform(-SPAWN_XY_JITTER,
                                                                                  SPAWN_XY_JITTER, 2)
        z += float(ground.height_at(xy)) + SPAWN_CLEARANCE
    base = [xy[0], xy[1], z, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    return np.concatenate((base, joints)), joints


def evaluation_ground(card_env: dict, level: int | None) -> Ground | None:
    """The deploy loop's ground: None (the plane), or every tile at ``level`` of the policy's terrain settings
    (its card's ``env.terrain``) and seed, the ground ``play.py --terrain rough`` gives the env."""
    if level is None:
        return None
    terrain = {**card_env.get("terrain", {}), "type": "rough", "fixed_level": level}
    if not 0 <= level < terrain.get("num_levels", 5):
        raise ValueError(f"terrain level {level}: the policy's terrain has levels 0..{terrain.get('num_levels', 5) - 1}")
    return from_settings(terrain, card_env["sim"].get("seed", 0))


def _simulation(onnx_path: str, run: Run, physics: Physics, controller: str, level: int | None = None):
    """(model, data, controller, control period [s], physics steps per tick) of a fresh simulation of the
    ONNX's robot under ``physics`` at the run's random start, on the plane or rough ``level``."""
    card = Card.from_file(onnx_path)
    robot = robots.ROBOTS[card.env["robot"]["name"]]
    ground = evaluation_ground(card.env, level)
    model = build_model(robot, physics, card.env["robot"], ground)
    data = mujoco.MjData(model)
    data.qpos[:], data.ctrl[:] = initial_state(model, robot, card.env["robot"], card.env["sim"].get("seed", 0),
                                               run.start, ground)
    mujoco.mj_forward(model, data)
    sim = card.env["sim"]  # the policy's control period: decimation x its training timestep (the MJCF's if unset)
    dt = sim["decimation"] * physics_timestep(robot, sim.get("timestep"))
    if controller == "policy":
        ctrl = Controller(onnx_path, model, dt=dt, ground=ground)
    else:
        from .baselines.loop import BaselineController

        ctrl = BaselineController(onnx_path, model, dt, controller, ground=ground)
    ctrl.reset_state(data)
    return model, data, ctrl, dt, max(1, round(dt / physics.timestep))


def run_path(onnx_path: str, run: Run, physics: Physics, max_duration: float | None = None,
             controller: str = "policy", level: int | None = None) -> dict:
    """One evaluation run (a path suite's, ``deploy.suites``) from its random start in a fresh simulation (cut
    after ``max_duration`` s); the evaluation protocol's record with the torso height. ``controller``: the ONNX policy, or
    a baseline (``deploy.baselines.loop``: decoupled -- the ONNX is its legs policy --, wbik -- the ONNX's card
    only); on the plane, or with every tile at rough ``level`` (``evaluation_ground``)."""
    model, data, ctrl, dt, decimation = _simulation(onnx_path, run, physics, controller, level)
    commander = Commander([run])
    commander.begin(*(x[None] for x in ctrl.ee_pose_t(data)))
    scored_from, total = tr.APPROACH_S + tr.SETTLE_S, run.total_duration
    steps = math.ceil(min(total, max_duration or total) / dt)
    samples, fell_at = [], None
    for k in range(steps):
        t_next = (k + 1) * dt
        frames = Frames(*(x[None] for x in ctrl.frames(data)[2:]))
        pos_des, quat_des = (x[0] for x in commander.desired(np.array([t_next]), frames))
        ctrl.set_commands(run.base_command(t_next - scored_from), pos_des, quat_des, pos_des, quat_des)
        data.ctrl[:] = ctrl.act(data)
        for _ in range(decimation):
            mujoco.mj_step(model, data)
        ctrl.update_contacts(data)
        fell_at = t_next if ctrl.fell(data) else None
        # as envs.eval.rollout: the steps of the scored phase before any fall are scored
        samples.append((*ctrl.ee_pose_t(data), pos_des, quat_des, ctrl.base_height(data),
                        fell_at is None and scored_from <= t_next <= total))
        if fell_at is not None:
            break
    scored = np.array([s[-1] for s in samples])
    return {"suite": run.suite, "state": run.state, "speed": run.speed, "start": run.start,
            "falls": int(fell_at is not None), "bad_actions": ctrl.bad_actions,
            # as envs.eval.rollout: a fall before the scored phase (its first tick counts as scored)
            "approach_falls": int(fell_at is not None and fell_at < scored_from - 0.5 * dt),
            "duration_s": round(int(scored.sum()) * dt, 3), "name": f"{run.path.name}_{run.speed:g}",
            "physics": physics.label, "controller": controller,
            "terrain": "plane" if level is None else f"rough level {level}", **record_metrics(*zip(*samples), dt=dt)}


def record_metrics(pos, quat, pos_des, quat_des, height, scored, dt: float) -> dict:
    """The tracking metrics (``deploy.metrics``) and torso height [m] (mean, minimum) of one run over its
    ``scored`` steps, from per-step samples (T of each: EE pose in T, its desired pose, torso height)."""
    pos, quat, pos_des, quat_des, height, scored = (np.array(x) for x in (pos, quat, pos_des, quat_des, height, scored))
    metrics = tracking_metrics(pos[:, None], quat[:, None], pos_des[:, None], quat_des[:, None], scored[:, None], dt)[0]
    heights = (float(height[scored].mean()), float(height[scored].min())) if scored.any() else (None, None)
    return {**metrics, "height_mean": heights[0], "height_min": heights[1]}


def path_runs(suites, paths=()) -> list[Run]:
    """The deploy loop's runs: those of the path ``suites`` (``deploy.suites``, standing) and of own ``paths``
    (``PosePath``s, played as timed)."""
    valid = path_suites()
    unknown = [s for s in suites if s not in valid]
    if unknown:
        raise ValueError(f"the deployment loop runs the path suites {sorted(valid)}; got {unknown}")
    return build_runs(suites, ["standing"], paths)


def run_suites(onnx_path: str, suites, physics: Physics, max_runs: int | None = None,
               max_duration: float | None = None, paths=(), starts: int = 1, controller: str = "policy",
               level: int | None = None) -> list[dict]:
    """The runs of the path ``suites`` and of own ``paths`` (``path_runs``), each from ``starts`` random
    starts."""
    recs = []
    for run in path_runs(suites, paths)[:max_runs]:
        for r in with_starts([run], starts):
            recs.append(run_path(onnx_path, r, physics, max_duration=max_duration, controller=controller,
                                 level=level))
            dr = "-" if recs[-1]["dr"] is None else f"{recs[-1]['dr']:.4f} m"
            print(f"  [{physics.label}] {recs[-1]['name']} start {r.start}: dr {dr}, falls {recs[-1]['falls']}",
                  flush=True)
    return recs


def _cell(recs, key, spec) -> str:
    vals = [r[key] for r in recs if r.get(key) is not None]
    return f"{format(float(np.mean(vals)), spec)} ± {format(float(np.std(vals)), spec)}" if vals else "-"


def sim_to_sim(onnx_path: str, suites, others=(Physics(),), out_dir: str | None = None, max_runs: int | None = None,
               max_duration: float | None = None, paths=(), starts: int = 1,
               controller: str = "policy", level: int | None = None) -> dict[str, list[dict]]:
    """The runs at the policy's training physics (its card) and at each of ``others`` (the same starts): a
    side-by-side table of mean ± std over the starts and falls/starts per run, and per other setting the change
    of the mean dr and dtheta over every run against the training physics; on the plane or rough ``level``."""
    card = Card.from_file(onnx_path)
    trained = Physics.trained(card.env["sim"], robots.ROBOTS[card.env["robot"]["name"]])
    settings = list(dict.fromkeys((trained, *others)))
    results = {p.label: run_suites(onnx_path, suites, p, max_runs, max_duration, paths, starts, controller, level)
               for p in settings}
    labels = list(results)
    head = " | ".join(f"{q} {label}" for q in ("dr [m]", "dtheta [deg]") for label in labels)
    lines = [f"Policy: {onnx_path} ({card.describe()}), run as {controller}; {starts} random start(s) per run"
             + (f"; on rough level {level}" if level is not None else "")
             + (f"; cut at {max_duration:g} s" if max_duration else "") + ".", "",
             f"| run | {head} | torso h min [m] {' / '.join(labels)} | falls/starts {' / '.join(labels)} |",
             "|---|" + "---|" * (2 * len(labels) + 2)]
    for name in dict.fromkeys(r["name"] for r in results[labels[0]]):
        runs = [[r for r in results[label] if r["name"] == name] for label in labels]
        low = [min((r["height_min"] for r in rs if r.get("height_min") is not None), default=float("nan")) for rs in runs]
        cells = [_cell(rs, key, spec) for key, spec in (("dr", ".4f"), ("dtheta", ".2f")) for rs in runs]
        falls = [f"{sum(r['falls'] for r in rs)}/{len(rs)}" for rs in runs]
        lines.append(f"| {name} | {' | '.join(cells)} | {' / '.join(f'{h:.3f}' for h in low)} | {' / '.join(falls)} |")
    lines.append("")
    lines += [f"{label} against the training physics ({labels[0]}): {change_line(results[labels[0]], results[label])}"
              for label in labels[1:]]
    table = "\n".join(lines) + "\n"
    print(table)
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
        write_text(os.path.join(out_dir, "sim_to_sim.json"), json.dumps(results, indent=1))
        write_text(os.path.join(out_dir, "sim_to_sim.md"), table)
    return results


def mean_change(reference: list[dict], other: list[dict], key: str) -> float:
    """Relative change of the mean ``key`` over every scored run: mean(other) / mean(reference) - 1."""
    ref, oth = ([r[key] for r in recs if r.get(key) is not None] for recs in (reference, other))
    return float(np.mean(oth) / np.mean(ref) - 1.0) if ref and oth else float("nan")


def change_line(reference: list[dict], other: list[dict]) -> str:
    dr, dtheta = mean_change(reference, other, "dr"), mean_change(reference, other, "dtheta")
    falls = [sum(r["falls"] for r in recs) for recs in (reference, other)]
    ok = max(abs(dr), abs(dtheta)) <= 0.2 and falls[1] <= falls[0]
    return (f"mean dr {dr:+.1%}, mean dtheta {dtheta:+.1%}, falls {falls[1]} vs {falls[0]} "
            f"({'within' if ok else 'NOT within'} 20 %)")
