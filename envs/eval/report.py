"""Evaluation outputs (docs/design.md, "Evaluation protocol"): ``metrics.json`` records, markdown tables
shaped like the paper's tables 1 and 3, and PNG plots (desired vs measured EE position and velocity, the 3D
path, foot heights)."""

from __future__ import annotations

import json
import os
from collections import defaultdict

import matplotlib
import numpy as np

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt  # noqa: E402
import torch  # noqa: E402

from cfg.files import atomic_path, write_text  # noqa: E402
from deploy.suites import table_rows  # noqa: E402

from .metrics import tracking_metrics, velocities  # noqa: E402
from .rollout import Trace  # noqa: E402

RECORD_KEYS = ("suite", "state", "speed", "start", "dr", "dtheta", "dr_dot", "dtheta_dot", "dr_rmse", "dtheta_rmse",
               "height_mean", "height_min", "vel_error", "falls", "approach_falls", "duration_s")


def records(trace: Trace, extra: dict | None = None) -> list[dict]:
    """One record per run and start in the evaluation protocol's format (the metrics of ``deploy.metrics``),
    plus the name, the start, the RMSE of the velocities, dr_max, the torso height (mean and minimum over the
    scored steps [m]), the base velocity error ``vel_error`` (mean |v_cmd,xy - v_xy| over the scored steps
    [m/s]: drift when standing), ``swing_ratio``, foot name -> ``swing_peak_ratios`` (None standing),
    ``contact_match``, foot name -> ``contact_match`` (the contact timing against the schedule), whether a fall came
    during the approach (``approach_falls``; such a run has no scored steps
    and no errors) and whether the evaluation stopped before the run's end (``cut``, ``--max-duration``); ``extra`` is added to every record (e.g. the perturbation)."""
    metrics = tracking_metrics(trace.pos, trace.quat, trace.pos_des, trace.quat_des, trace.scored, trace.dt)
    feet = trace.feet or tuple(f"foot {f}" for f in range(trace.foot_height.shape[-1]))
    out = []
    for b, (run, m) in enumerate(zip(trace.runs, metrics)):
        scored = trace.scored[:, b]
        scored_s = float(scored.sum()) * trace.dt
        height = {"height_mean": None, "height_min": None, "vel_error": None, "swing_ratio": None,
                  "contact_match": None}
        if scored_s > 0:  # else it fell (or was cut) before the scored phase: no errors to report
            h = trace.height[scored, b]
            vel = (trace.base_cmd[scored, b, :2] - trace.base_vel[scored, b, :2]).norm(dim=-1)
            swing = swing_peak_ratios(trace.foot_height[:, b].numpy(), trace.swing_cmd[:, b].numpy(), scored.numpy())
            height = {"height_mean": float(h.mean()), "height_min": float(h.min()), "vel_error": float(vel.mean()),
                      "swing_ratio": None if all(v is None for v in swing) else dict(zip(feet, swing)),
                      "contact_match": None if trace.contact is None else dict(zip(feet, contact_match(
                          trace.contact[:, b], trace.contact_cmd[:, b], scored)))}
        rec = {"suite": run.suite, "state": run.state, "speed": run.speed, "start": run.start, **m, **height,
               "falls": int(trace.fell[b]), "approach_falls": int(trace.fell_in_approach[b]),
               "duration_s": round(scored_s, 3), "cut": bool(float(trace.time[-1]) < run.total_duration - 0.5 * trace.dt),
               "name": run.name, **(extra or {})}
        out.append(rec)
    return out


def contact_match(contact: torch.Tensor, contact_cmd: torch.Tensor, scored: torch.Tensor) -> list[float]:
    """Per foot, the share of the scored steps whose measured contact is the schedule's (in contact when the gait
    wants it down, in the air when it wants it up): 1 for a foot that keeps the commanded timing, 0.5 for one
    that never lifts under a gait with half its time in swing. contact, contact_cmd (T, F) bool, scored (T,)."""
    agree = (contact[scored] == contact_cmd[scored]).float()  # (S, F)
    return [float(v) for v in agree.mean(dim=0)]


def swing_peak_ratios(foot_height: np.ndarray, swing_cmd: np.ndarray, scored: np.ndarray) -> list[float | None]:
    """Per foot, how high it lifts against the schedule: the mean over its complete commanded swings within the
    scored steps (a swing = a maximal run of steps with swing_cmd > 0 that neither starts at the first scored
    step nor ends at the last) of max(measured height) / max(commanded height) over the swing; None for a foot
    without a complete swing (a standing run). foot_height, swing_cmd (T, F) [m], scored (T,) bool."""
    idx = np.flatnonzero(scored)
    if len(idx) < 3:
        return [None] * foot_height.shape[1]
    h, cmd = foot_height[idx[0] : idx[-1] + 1], swing_cmd[idx[0] : idx[-1] + 1]
    out = []
    for f in range(h.shape[1]):
        swing = np.concatenate([[False], cmd[:, f] > 0.0, [False]])
        edges = np.flatnonzero(np.diff(swing.astype(np.int8)))  # starts (rises) and ends (falls), paired
        ratios = [h[a:b, f].max() / cmd[a:b, f].max() for a, b in zip(edges[::2], edges[1::2])
                  if a > 0 and b < len(h)]  # swings cut by the scored window's ends are left out
        out.append(float(np.mean(ratios)) if ratios else None)
    return out


def write_json(recs: list[dict], path: str) -> None:
    write_text(path, json.dumps(recs, indent=1))


def _values(recs, key) -> list[float]:
    return [r[key] for r in recs if r.get(key) is not None]


def _mean(recs, key, spec: str) -> str:
    """Mean over the scored runs, formatted; "-" when every run fell before its scored phase."""
    vals = _values(recs, key)
    return format(sum(vals) / len(vals), spec) if vals else "-"


def _spread(recs, key, spec: str) -> str:
    """"mean +- std" over the scored runs and starts (std 0 for one run)."""
    vals = _values(recs, key)
    if not vals:
        return "-"
    return f"{format(float(np.mean(vals)), spec)} ± {format(float(np.std(vals)), spec)}"


def _height(recs) -> str:
    """Torso height over the scored paths: mean of the runs' means / lowest point [m]."""
    means, mins = _values(recs, "height_mean"), _values(recs, "height_min")
    return f"{np.mean(means):.3f} / {min(mins):.3f}" if means else "-"


def _falls(recs) -> str:
    """falls/starts (of which during the approach)."""
    approach = sum(r.get("approach_falls", 0) for r in recs)
    return f"{sum(r['falls'] for r in recs)}/{len(recs)} ({approach})"


def markdown_tables(recs: list[dict]) -> str:
    """Table A (paper table 1): RMSE per motion and speed. Table B (paper table 3): errors per motion,
    standing and walking (over speeds, axes and starts). Cells are mean ± std over runs and starts;
    falls/starts counts every run (in brackets: falls during the approach)."""
    lines = ["| Motion | State | v_EE [m/s] | dr RMSE [m] | dr_dot RMSE [m/s] | torso h mean / min [m] "
             "| falls/starts (approach) |", "|---|---|---|---|---|---|---|"]
    groups = defaultdict(list)
    for r in recs:
        groups[(r["suite"], r["state"], r["speed"])].append(r)
    for suite, label in table_rows():
        for (s, state, speed), rs in sorted(groups.items(), key=lambda kv: (kv[0][1], kv[0][2])):
            if s == suite:
                lines.append(f"| {label} | {state} | {speed:g} | {_spread(rs, 'dr_rmse', '.4f')} | "
                             f"{_spread(rs, 'dr_dot_rmse', '.4f')} | {_height(rs)} | {_falls(rs)} |")
    lines += ["", "| Type | State | dr [m] | dtheta [deg] | dr_dot [m/s] | dtheta_dot [rad/s] | torso h mean / min [m] "
              "| base v error [m/s] | falls/starts (approach) |", "|---|---|---|---|---|---|---|---|---|"]
    for suite, label in table_rows():
        for state in ("standing", "walking"):
            rs = [r for r in recs if r["suite"] == suite and r["state"] == state]
            if rs:
                lines.append(f"| {label} | {state} | {_spread(rs, 'dr', '.4f')} | {_spread(rs, 'dtheta', '.2f')} | "
                             f"{_spread(rs, 'dr_dot', '.4f')} | {_spread(rs, 'dtheta_dot', '.4f')} | {_height(rs)} | "
                             f"{_spread(rs, 'vel_error', '.3f')} | {_falls(rs)} |")
    return "\n".join(lines) + "\n"


def _save(fig, path: str) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)


def plot_run(trace: Trace, b: int, path: str) -> None:
    """Desired vs measured position and velocity over time, and the 3D path, of run b."""
    t = trace.time.numpy()
    pos, pos_des = trace.pos[:, b].numpy(), trace.pos_des[:, b].numpy()
    v, _ = velocities(trace.pos[:, b:b + 1], trace.quat[:, b:b + 1], trace.dt)
    v_des, _ = velocities(trace.pos_des[:, b:b + 1], trace.quat_des[:, b:b + 1], trace.dt)
    fig = plt.figure(figsize=(14, 4.5))
    ax_p, ax_v = fig.add_subplot(1, 3, 1), fig.add_subplot(1, 3, 2)
    for i, (axis, color) in enumerate(zip("xyz", ("tab:red", "tab:green", "tab:blue"))):
        ax_p.plot(t, pos_des[:, i], "--", color=color, label=f"{axis} desired")
        ax_p.plot(t, pos[:, i], color=color, label=f"{axis} measured")
        ax_v.plot(t, v_des[:, 0, i].numpy(), "--", color=color)
        ax_v.plot(t, v[:, 0, i].numpy(), color=color, alpha=0.8)
    scored = trace.scored[:, b].numpy()
    if scored.any():
        for ax in (ax_p, ax_v):
            ax.axvspan(t[scored.argmax()], t[len(scored) - 1 - scored[::-1].argmax()], color="0.92", zorder=0)
    ax_p.set(xlabel="time [s]", ylabel="EE position in T [m]", title=trace.runs[b].name)
    ax_v.set(xlabel="time [s]", ylabel="EE velocity in T [m/s]", ylim=(-1.0, 1.0))
    ax_p.legend(fontsize=7, ncol=3)
    ax3 = fig.add_subplot(1, 3, 3, projection="3d")
    ax3.plot(*pos_des[scored].T, "--k", label="desired")
    ax3.plot(*pos[scored].T, "tab:orange", label="measured")
    if scored.any():  # equal axes: a cube around both paths, so offsets look as large as they are
        both = np.concatenate((pos_des[scored], pos[scored]))
        centre, half = (both.max(0) + both.min(0)) / 2, max((both.max(0) - both.min(0)).max() / 2, 0.05)
        ax3.set(xlim=(centre[0] - half, centre[0] + half), ylim=(centre[1] - half, centre[1] + half),
                zlim=(centre[2] - half, centre[2] + half))
        ax3.set_box_aspect((1, 1, 1))
    ax3.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
    ax3.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, path)


def plot_feet(trace: Trace, b: int, path: str) -> None:
    """Measured foot heights of run b (gait runs)."""
    t = trace.time.numpy()
    fig, ax = plt.subplots(figsize=(10, 3.5))
    for f, name in enumerate(("LF", "LH", "RF", "RH")):
        ax.plot(t, trace.foot_height[:, b, f].numpy(), label=name)
    ax.set(xlabel="time [s]", ylabel="foot height [m]", title=f"{trace.runs[b].name}: foot heights")
    ax.legend(ncol=4, fontsize=8)
    fig.tight_layout()
    _save(fig, path)


def conditions_line(recs: list[dict], perturbation: bool = True) -> str:
    """A table's first lines naming what its records measured: the policies (``policy``: checkpoint, task,
    iteration), the random starts per run, and what is not the default: the perturbation (not none; left out with
    ``perturbation=False``, for a table with a row per perturbation), the ground (not the plane), runs cut short
    by ``--max-duration`` (``cut``)."""
    sources = list(dict.fromkeys(r["policy"] for r in recs if r.get("policy")))
    per_run = defaultdict(int)  # a run: a policy's path under one perturbation on one ground
    for r in recs:
        per_run[(r.get("policy"), r["name"], r.get("perturbation", "none"), r.get("terrain", "plane"))] += 1
    lines = [f"Policy: {'; '.join(sources)}."] if sources else []
    if per_run:
        lines.append(f"Random starts per run: {min(per_run.values())}.")
    perturbed = sorted({r.get("perturbation", "none") for r in recs} - {"none"}) if perturbation else []
    grounds = sorted({r.get("terrain", "plane") for r in recs} - {"plane"})
    parts = ([f"under the perturbation {', '.join(perturbed)}"] if perturbed else []) + (
        [f"on {', '.join(grounds)} ground"] if grounds else [])
    if parts:
        line = " and ".join(parts)
        lines.append(f"{line[:1].upper()}{line[1:]}.")
    cut = sorted({r["name"] for r in recs if r.get("cut")})
    if cut:
        lines.append(f"**Cut by --max-duration: {len(cut)} run(s) end before their path does "
                     f"({', '.join(cut[:3])}{', ...' if len(cut) > 3 else ''}).**")
    return "\n".join(lines) + "\n\n" if lines else ""


def write_outputs(trace: Trace, out_dir: str, previous: list[dict] | None = None, extra: dict | None = None) -> list[dict]:
    """metrics.json, tables.md and the plots (of start 0 of every run) of a trace, merged with the records of
    earlier batches (``extra``: added to every record); each file is written atomically."""
    os.makedirs(out_dir, exist_ok=True)
    recs = (previous or []) + records(trace, extra)
    for b, run in enumerate(trace.runs):
        if run.start != 0:
            continue
        plot_run(trace, b, os.path.join(out_dir, f"{run.name}.png"))
        if run.state == "walking":
            plot_feet(trace, b, os.path.join(out_dir, f"{run.name}_feet.png"))
    write_json(recs, os.path.join(out_dir, "metrics.json"))
    write_text(os.path.join(out_dir, "tables.md"), conditions_line(recs) + markdown_tables(recs))
    return recs
