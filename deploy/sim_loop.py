"""A plain MuJoCo loop around the ONNX controller, as a robot's onboard computer would run it, and a
sim-to-sim check: the same runs at the policy's training physics (read from the ONNX card), at the paper's
400 Hz Newton and at another setting (default 1 kHz Newton), with the paper's metrics for each and the change
of the mean dr and dtheta against the training physics (the sim-to-sim check: within 20 %). numpy + mujoco +
onnxruntime only.

    python play.py --onnx exports/policy.onnx --eval linear,circle [--timestep 0.001 --solver cg]
    python play.py --onnx legs.onnx --controller decoupled     # a baseline (deploy.baselines.loop)

Each run starts from random start k (``initial_state``: the training reset distribution, the default pose
with U(+-init_joint_noise) joint offsets and a U(+-init_yaw_range) heading, drawn by numpy from (seed, k), so
every physics setting of a sim-to-sim check starts alike; not the env suites' torch draws), on flat ground;
the EE follows the approach (6 s), settle (1 s) and the path (``deploy.trajectories``) at the run's speed;
metrics and torso height over the path phase as in ``envs.eval``. A run ends early (and is counted as a fall,
during the approach or not) at the evaluation's fall (``deploy.fall``). World-frame paths are anchored at the
task frame where the scored phase starts.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass

import mujoco
import numpy as np
import onnxruntime as ort

import robots
from cfg.files import write_text
from robots.spec import SOLVERS, apply_physics, physics_timestep, robot_spec

from . import se3
from . import trajectories as tr
from .controller import Card, Controller

PATHS = {"linear": [tr.linear(a) for a in range(3)], "circle": [tr.circle()], "semicircle": [tr.semicircle()],
         "workspace_sweep": [tr.workspace_sweep()], "rotation": [tr.rotation(a) for a in range(3)],
         "turning_line": [tr.turning_line()]}
SPEEDS = {"linear": (0.05, 0.1), "circle": (0.05, 0.1, 0.2), "semicircle": (0.1, 0.2), "workspace_sweep": (0.2,),
          "rotation": (1.0,), "turning_line": (1.0,)}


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


def build_model(robot, physics: Physics, robot_cfg: dict) -> mujoco.MjModel:
    """The robot as trained (``robot_cfg``: the card's ``env.robot``) under another ``physics``."""
    spec = robot_spec(robot, robot_cfg["fixed_base"], robot_cfg["fixed_base_height"],
                      robot_cfg.get("arm_gravity_compensation", 0.0))
    model = spec.compile()
    apply_physics(model, physics.timestep, physics.solver, physics.iterations, physics.tolerance)
    return model


def _metrics(pos, quat, pos_des, quat_des, dt) -> dict:
    """dr, dtheta, dr_dot, dtheta_dot (means and RMSE) as ``envs.eval.metrics``."""
    v, v_des = np.diff(pos, axis=0) / dt, np.diff(pos_des, axis=0) / dt
    w = se3.boxminus(quat[1:], quat[:-1]) / dt
    w_des = se3.boxminus(quat_des[1:], quat_des[:-1]) / dt
    errs = {"dr": np.linalg.norm(pos - pos_des, axis=-1),
            "dtheta": np.degrees(se3.quat_angle(quat, quat_des)),
            "dr_dot": np.linalg.norm(v - v_des, axis=-1), "dtheta_dot": np.linalg.norm(w - w_des, axis=-1)}
    out = {}
    for k, e in errs.items():
        out[k], out[f"{k}_rmse"] = float(e.mean()), float(np.sqrt((e ** 2).mean()))
    return out


def initial_state(model: mujoco.MjModel, robot, robot_cfg: dict, seed: int, start: int) -> tuple[np.ndarray, np.ndarray]:
    """(qpos, ctrl) of random start ``start``: default joints + U(+-init_joint_noise) (clipped to the joint
    limits), base at the spawn height with a U(+-init_yaw_range) heading."""
    rng = np.random.default_rng([seed, start])
    default = robot.default_pose(robot_cfg.get("default_arm_pos"))
    noise = robot_cfg.get("init_joint_noise", 0.0)
    joints = default + rng.uniform(-noise, noise, len(default))
    lo, hi = model.jnt_range[model.actuator_trnid[:, 0]].T
    joints = np.clip(joints, lo, hi)
    if robot_cfg["fixed_base"]:
        return joints, joints
    yaw = rng.uniform(-robot_cfg.get("init_yaw_range", 0.0), robot_cfg.get("init_yaw_range", 0.0))
    base = [0.0, 0.0, robot.spawn_base_height, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    return np.concatenate((base, joints)), joints


def run_path(onnx_path: str, path: tr.Path, speed: float, physics: Physics, base_command=(0.0, 0.0, 0.0),
             max_duration: float | None = None, start: int = 0, controller: str = "policy") -> dict:
    """One evaluation run from random start ``start`` in a fresh simulation (cut after ``max_duration`` s);
    the evaluation protocol's record with the torso height. ``controller``: the ONNX policy, or a baseline
    (``deploy.baselines.loop``: decoupled -- the ONNX is its legs policy --, wbik -- the ONNX's card only)."""
    card = Card.from_session(ort.InferenceSession(onnx_path, providers=["CPUExecutionProvider"]))
    robot = robots.ROBOTS[card.env["robot"]["name"]]
    model = build_model(robot, physics, card.env["robot"])
    data = mujoco.MjData(model)
    data.qpos[:], data.ctrl[:] = initial_state(model, robot, card.env["robot"], card.env["sim"].get("seed", 0), start)
    mujoco.mj_forward(model, data)
    sim = card.env["sim"]  # the policy's control period: decimation x its training timestep (the MJCF's if unset)
    dt = sim["decimation"] * physics_timestep(robot, sim.get("timestep"))
    decimation = max(1, round(dt / physics.timestep))
    if controller == "policy":
        ctrl = Controller(onnx_path, model, dt=dt)
    else:
        from .baselines.loop import BaselineController

        ctrl = BaselineController(onnx_path, model, dt, controller)
    ctrl.reset_state(data)
    start_pose = ctrl.ee_pose_t(data)
    scored_from = tr.APPROACH_S + tr.SETTLE_S
    total = scored_from + path.duration(speed)
    steps = math.ceil(min(total, max_duration or total) / dt)
    samples, fell, fell_at, anchor = [], False, None, None
    for k in range(steps):
        t_next = (k + 1) * dt
        if anchor is None and t_next >= scored_from and getattr(path, "frame", "task") == "world":
            anchor = ctrl.frames(data)[2:]  # (yaw, origin) of T where the scored phase starts
        pos_des, quat_des = _desired(t_next, path, speed, start_pose, ctrl.frames(data), anchor)
        ctrl.set_commands(base_command if t_next > scored_from else (0.0, 0.0, 0.0), pos_des, quat_des, pos_des,
                          quat_des)
        data.ctrl[:] = ctrl.act(data)
        for _ in range(decimation):
            mujoco.mj_step(model, data)
        ctrl.update_contacts(data)
        if ctrl.fell(data):
            fell, fell_at = True, t_next
            break
        if t_next >= scored_from:
            ee_pos, ee_quat = ctrl.ee_pose_t(data)
            samples.append((ee_pos, ee_quat, pos_des, quat_des, float(data.qpos[2])))
    suite = next((k for k, paths in PATHS.items() if any(p is path for p in paths)), "path")
    record = {"suite": suite, "state": "walking" if any(base_command) else "standing", "speed": speed,
              "start": start, "falls": int(fell), "bad_actions": ctrl.bad_actions,
              # as envs.eval.rollout: a fall before the scored phase (its first tick counts as scored)
              "approach_falls": int(fell and fell_at < scored_from - 0.5 * dt),
              "duration_s": round(len(samples) * dt, 3), "name": f"{path.name}_{speed:g}", "physics": physics.label,
              "controller": controller}
    if len(samples) > 2:
        pos, quat, pd, qd, height = (np.array(x) for x in zip(*samples))
        record.update(_metrics(pos, quat, pd, qd, dt))
        record.update(height_mean=float(height.mean()), height_min=float(height.min()))
    return record


def _desired(t, path, speed, start_pose, frames, anchor):
    """Approach (lerp / slerp from ``start_pose``), settle, then the path; a world-frame path's poses are fixed
    in T at ``anchor`` = (yaw, origin) and expressed in the current T (``frames``: Controller.frames)."""
    first, first_quat = path.pose(0.0, speed)
    if t < tr.APPROACH_S + tr.SETTLE_S:
        a = min(t / tr.APPROACH_S, 1.0)
        start_pos, start_quat = start_pose
        return start_pos + a * (first - start_pos), se3.slerp(start_quat, first_quat, a)
    pos, quat = path.pose(t - tr.APPROACH_S - tr.SETTLE_S, speed)
    if anchor is None:
        return pos, quat
    (anchor_yaw, anchor_origin), (_, _, yaw, origin) = anchor, frames
    pos_w, quat_w = anchor_origin + se3.quat_apply(anchor_yaw, pos), se3.quat_mul(anchor_yaw, quat)
    return se3.quat_apply_inv(yaw, pos_w - origin), se3.quat_mul(se3.quat_conj(yaw), quat_w)


def run_suites(onnx_path: str, suites, physics: Physics, max_runs: int | None = None,
               max_duration: float | None = None, paths=(), starts: int = 1, controller: str = "policy") -> list[dict]:
    """The runs of the path ``suites`` and of own ``paths`` (``PosePath``s, played as timed), each from
    ``starts`` random starts."""
    unknown = [s for s in suites if s not in PATHS]
    if unknown:
        raise ValueError(f"the deployment loop runs the path suites {sorted(PATHS)}; got {unknown}")
    runs = [(path, speed) for suite in suites for speed in SPEEDS[suite] for path in PATHS[suite]]
    runs += [(path, 1.0) for path in paths]
    recs = []
    for path, speed in runs[:max_runs]:
        for start in range(starts):
            recs.append(run_path(onnx_path, path, speed, physics, max_duration=max_duration, start=start,
                                 controller=controller))
            r = recs[-1]
            print(f"  [{physics.label}] {r['name']} start {start}: dr {r.get('dr', float('nan')):.4f} m, "
                  f"falls {r['falls']}", flush=True)
    return recs


def _cell(recs, key, spec) -> str:
    vals = [r[key] for r in recs if r.get(key) is not None]
    return f"{format(float(np.mean(vals)), spec)} ± {format(float(np.std(vals)), spec)}" if vals else "-"


def sim_to_sim(onnx_path: str, suites, others=(Physics(),), out_dir: str | None = None, max_runs: int | None = None,
               max_duration: float | None = None, paths=(), starts: int = 1,
               controller: str = "policy") -> dict[str, list[dict]]:
    """The runs at the policy's training physics (its card) and at each of ``others`` (the same starts): a
    side-by-side table of mean ± std over the starts and falls/starts per run, and per other setting the change
    of the mean dr and dtheta over every run against the training physics."""
    card = Card.from_session(ort.InferenceSession(onnx_path, providers=["CPUExecutionProvider"]))
    trained = Physics.trained(card.env["sim"], robots.ROBOTS[card.env["robot"]["name"]])
    settings = list(dict.fromkeys((trained, *others)))
    results = {p.label: run_suites(onnx_path, suites, p, max_runs, max_duration, paths, starts, controller)
               for p in settings}
    labels = list(results)
    head = " | ".join(f"{q} {label}" for q in ("dr [m]", "dtheta [deg]") for label in labels)
    lines = [f"| run | {head} | torso h min [m] {' / '.join(labels)} | falls/starts {' / '.join(labels)} |",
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


def main_from_play(args) -> None:
    """``play.py --onnx``: the deployment loop at the training physics, at the paper's 400 Hz Newton and at
    ``--timestep`` / ``--solver`` (default 1 kHz Newton): the sim-to-sim check, of ``--controller``."""
    paths = [tr.load_path(f) for f in getattr(args, "path", [])]
    suites = [s for s in (args.eval or ("" if paths else "linear")).split(",") if s]
    others = (Physics(), Physics(timestep=args.timestep, solver=args.solver))
    sim_to_sim(args.onnx, suites, others, args.out, max_duration=args.max_duration, paths=paths, starts=args.starts,
               controller=getattr(args, "controller", None) or "policy")
