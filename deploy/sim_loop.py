"""A plain MuJoCo loop around the ONNX controller, as a robot's onboard computer would run it, and a
sim-to-sim check: the same runs at the training settings (400 Hz, Newton) and at other physics settings
(e.g. 1 kHz and the CG solver), with the paper's metrics for both. numpy + mujoco + onnxruntime only.

    python play.py --onnx exports/policy.onnx --eval linear,circle [--timestep 0.001 --solver cg]

Each run: the robot starts at its default pose on flat ground, the EE follows the approach (6 s), settle
(1 s) and the path (``deploy.trajectories``) at the run's speed; metrics over the path phase as in
``envs.eval.metrics``. A run ends early (and is counted as a fall) at the evaluation's fall (``deploy.fall``).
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
from robots.spec import robot_spec

from . import se3
from . import trajectories as tr
from .controller import Card, Controller

PATHS = {"linear": [tr.linear(a) for a in range(3)], "circle": [tr.circle()], "semicircle": [tr.semicircle()],
         "workspace_sweep": [tr.workspace_sweep()], "rotation": [tr.rotation(a) for a in range(3)],
         "turning_line": [tr.turning_line()]}
SPEEDS = {"linear": (0.05, 0.1), "circle": (0.05, 0.1, 0.2), "semicircle": (0.1, 0.2), "workspace_sweep": (0.2,),
          "rotation": (1.0,), "turning_line": (1.0,)}


@dataclass
class Physics:
    timestep: float = 0.0025  # [s]
    solver: str = "newton"  # newton | cg | pgs
    iterations: int | None = None

    @property
    def label(self) -> str:
        return f"{1 / self.timestep:.0f} Hz {self.solver}"


def build_model(robot, physics: Physics, robot_cfg: dict) -> mujoco.MjModel:
    """The robot as trained (``robot_cfg``: the card's ``env.robot``) under another ``physics``."""
    spec = robot_spec(robot, robot_cfg["fixed_base"], robot_cfg["fixed_base_height"],
                      robot_cfg.get("arm_gravity_compensation", 0.0))
    model = spec.compile()
    model.opt.timestep = physics.timestep
    model.opt.solver = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG,
                        "pgs": mujoco.mjtSolver.mjSOL_PGS}[physics.solver]
    if physics.iterations:
        model.opt.iterations = physics.iterations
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


def run_path(onnx_path: str, path: tr.Path, speed: float, physics: Physics, base_command=(0.0, 0.0, 0.0),
             max_duration: float | None = None) -> dict:
    """One evaluation run in a fresh simulation (cut after ``max_duration`` s); the record of SPEC 7."""
    card = Card.from_session(ort.InferenceSession(onnx_path, providers=["CPUExecutionProvider"]))
    robot = robots.ROBOTS[card.env["robot"]["name"]]
    model = build_model(robot, physics, card.env["robot"])
    data = mujoco.MjData(model)
    default = robot.default_pose(card.env["robot"].get("default_arm_pos"))
    if card.env["robot"]["fixed_base"]:
        data.qpos[:] = default
    else:
        data.qpos[:7] = [0.0, 0.0, robot.spawn_base_height, 1.0, 0.0, 0.0, 0.0]
        data.qpos[7:] = default
    data.ctrl[:] = default
    mujoco.mj_forward(model, data)
    dt = card.env["sim"]["decimation"] * 0.0025  # the policy's control period
    decimation = max(1, round(dt / physics.timestep))
    ctrl = Controller(onnx_path, model, dt=dt)
    ctrl.reset_state(data)
    start_pos, start_quat = ctrl.ee_pose_t(data)
    first, first_quat = path.pose(0.0, speed)
    total = tr.APPROACH_S + tr.SETTLE_S + path.duration(speed)
    steps = math.ceil(min(total, max_duration or total) / dt)
    samples, fell = [], False
    for k in range(steps):
        t_next = (k + 1) * dt
        pos_des, quat_des = _desired(t_next, path, speed, start_pos, start_quat, first, first_quat)
        ctrl.set_commands(base_command if t_next > tr.APPROACH_S + tr.SETTLE_S else (0.0, 0.0, 0.0),
                          pos_des, quat_des, pos_des, quat_des)
        data.ctrl[:] = ctrl.act(data)
        for _ in range(decimation):
            mujoco.mj_step(model, data)
        ctrl.update_contacts(data)
        if ctrl.fell(data):
            fell = True
            break
        if t_next >= tr.APPROACH_S + tr.SETTLE_S:
            ee_pos, ee_quat = ctrl.ee_pose_t(data)
            samples.append((ee_pos, ee_quat, pos_des, quat_des))
    suite = next((k for k, paths in PATHS.items() if any(p is path for p in paths)), "path")
    record = {"suite": suite,
              "state": "walking" if any(base_command) else "standing", "speed": speed, "falls": int(fell),
              "duration_s": round(len(samples) * dt, 3), "name": f"{path.name}_{speed:g}", "physics": physics.label}
    if len(samples) > 2:
        pos, quat, pd, qd = (np.array(x) for x in zip(*samples))
        record.update(_metrics(pos, quat, pd, qd, dt))
    return record


def _desired(t, path, speed, start_pos, start_quat, first, first_quat):
    """Approach (lerp / slerp), settle, then the path with the reference orientation."""
    if t < tr.APPROACH_S + tr.SETTLE_S:
        a = min(t / tr.APPROACH_S, 1.0)
        return start_pos + a * (first - start_pos), se3.slerp(start_quat, first_quat, a)
    return path.pose(t - tr.APPROACH_S - tr.SETTLE_S, speed)


def run_suites(onnx_path: str, suites, physics: Physics, max_runs: int | None = None,
               max_duration: float | None = None, paths=()) -> list[dict]:
    """The runs of the path ``suites`` and of own ``paths`` (``PosePath``s, played as timed)."""
    unknown = [s for s in suites if s not in PATHS]
    if unknown:
        raise ValueError(f"the deployment loop runs the path suites {sorted(PATHS)}; got {unknown}")
    runs = [(path, speed) for suite in suites for speed in SPEEDS[suite] for path in PATHS[suite]]
    runs += [(path, 1.0) for path in paths]
    recs = []
    for path, speed in runs[:max_runs]:
        recs.append(run_path(onnx_path, path, speed, physics, max_duration=max_duration))
        r = recs[-1]
        print(f"  [{physics.label}] {r['name']}: dr {r.get('dr', float('nan')):.4f} m, falls {r['falls']}", flush=True)
    return recs


def sim_to_sim(onnx_path: str, suites, other: Physics, out_dir: str | None = None, max_runs: int | None = None,
               max_duration: float | None = None, paths=()) -> dict[str, list[dict]]:
    """The runs at the training physics and at ``other``; a side-by-side table."""
    results = {}
    for physics in (Physics(), other):
        results[physics.label] = run_suites(onnx_path, suites, physics, max_runs, max_duration, paths)
    labels = list(results)
    lines = [f"| run | dr [m] {labels[0]} | dr [m] {labels[1]} | dtheta [deg] {labels[0]} | dtheta [deg] {labels[1]} |",
             "|---|---|---|---|---|"]
    for a, b in zip(*results.values()):
        lines.append(f"| {a['name']} | {a.get('dr', float('nan')):.4f} | {b.get('dr', float('nan')):.4f} | "
                     f"{a.get('dtheta', float('nan')):.3f} | {b.get('dtheta', float('nan')):.3f} |")
    table = "\n".join(lines) + "\n"
    print(table)
    if out_dir:
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, "sim_to_sim.json"), "w") as f:
            json.dump(results, f, indent=1)
        with open(os.path.join(out_dir, "sim_to_sim.md"), "w") as f:
            f.write(table)
    return results


def main_from_play(args) -> None:
    """``play.py --onnx``: the deployment loop at the training physics and at 1 kHz (sim-to-sim)."""
    paths = [tr.load_path(f) for f in getattr(args, "path", [])]
    suites = [s for s in (args.eval or ("" if paths else "linear")).split(",") if s]
    other = Physics(timestep=args.timestep, solver=args.solver)
    sim_to_sim(args.onnx, suites, other, args.out, max_duration=args.max_duration, paths=paths)
