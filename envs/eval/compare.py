"""The paper's controller comparison (its Table 3): the same suites, starts and metrics for each
controller, and a table shaped like the paper's with its numbers beside ours.

    policy     the evaluated whole-body policy (``--run`` / ``--checkpoint``)            paper row: Multi-critic (Ours)
    decoupled  a legs-only locomotion policy + the DLS arm IK (deploy.baselines.arm_ik)  paper row: Ma [12]
    wbik       whole-body differential IK, standing only (deploy.baselines.wbik)         paper row: Whole-body MPC

The decoupled baseline is the paper's "locomotion policy + separate arm controller" family (Ma, Taka); its
closest row is Ma's (a learned locomotion policy, a model-based arm controller). The whole-body IK is the
simplest honest stand-in for the whole-body MPC: kinematics only, no dynamics and no contact forces, so it
is run standing (its feet are equality tasks; it cannot step).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass

from deploy.suites import SUITES

from .report import _falls, _height, _mean


@dataclass(frozen=True)
class Controller:
    name: str
    label: str  # our row
    paper_row: str  # the row of the paper's Table 3 it stands for
    states: tuple[str, ...]  # the states (standing / walking) it can be run in


CONTROLLERS = {c.name: c for c in (
    Controller("policy", "whole-body policy", "Multi-critic (Ours)", ("standing", "walking")),
    Controller("decoupled", "decoupled: legs policy + DLS arm IK", "Ma [12]", ("standing", "walking")),
    Controller("wbik", "whole-body IK (kinematic, standing)", "Whole-body MPC", ("standing",)),
)}

# The paper's Table 3 (simulation): (type, controller, state) -> (dr [m], dtheta [deg], dr_dot [m/s],
# dtheta_dot [rad/s]); the rows our controllers stand for.
PAPER_TABLE3 = {
    ("linear", "Multi-critic (Ours)", "standing"): (0.0095, 1.6084, 0.0568, 0.1756),
    ("linear", "Multi-critic (Ours)", "walking"): (0.0093, 1.9926, 0.0559, 0.2176),
    ("linear", "Ma [12]", "standing"): (0.0232, 8.0863, 0.1411, 0.8823),
    ("linear", "Ma [12]", "walking"): (0.0573, 14.2652, 0.3562, 1.5563),
    ("linear", "Whole-body MPC", "standing"): (0.0207, 3.9522, 0.1291, 0.4311),
    ("linear", "Whole-body MPC", "walking"): (0.0195, 2.8417, 0.1221, 0.3100),
    ("circle", "Multi-critic (Ours)", "standing"): (0.0080, 0.9338, 0.0506, 0.1018),
    ("circle", "Multi-critic (Ours)", "walking"): (0.0137, 1.5921, 0.0865, 0.1736),
    ("circle", "Ma [12]", "standing"): (0.0269, 36.6286, 0.1663, 3.9952),
    ("circle", "Ma [12]", "walking"): (0.0425, 7.8882, 0.2653, 0.8600),
    ("circle", "Whole-body MPC", "standing"): (0.0239, 3.2007, 0.1497, 0.3491),
    ("circle", "Whole-body MPC", "walking"): (0.0327, 4.2238, 0.2044, 0.4607),
    ("workspace_sweep", "Multi-critic (Ours)", "standing"): (0.0233, 3.9257, 0.1477, 0.4323),
    ("workspace_sweep", "Multi-critic (Ours)", "walking"): (0.0408, 8.1143, 0.2520, 0.8876),
    ("workspace_sweep", "Ma [12]", "standing"): (0.0906, 8.6375, 0.5626, 0.9454),
    ("workspace_sweep", "Ma [12]", "walking"): (0.1514, 16.8287, 0.9439, 1.8366),
    ("workspace_sweep", "Whole-body MPC", "standing"): (0.3244, 38.2293, 2.0277, 4.1702),
    ("workspace_sweep", "Whole-body MPC", "walking"): (0.3346, 39.5757, 2.0915, 4.3170),
}
DEFAULT_SUITES = "linear,circle,workspace_sweep"
TYPES = tuple((name, SUITES[name].label) for name in DEFAULT_SUITES.split(","))  # the table's rows
METRICS = (("dr", ".4f"), ("dtheta", ".2f"), ("dr_dot", ".4f"), ("dtheta_dot", ".4f"))


def parse(spec: str) -> list[Controller]:
    """``"policy,decoupled"`` -> the controllers; an unknown name is a ValueError naming the closest."""
    names = [n for n in spec.split(",") if n]
    for n in names:
        if n not in CONTROLLERS:
            near = difflib.get_close_matches(n, list(CONTROLLERS), n=3, cutoff=0.0)
            raise ValueError(f"--compare: unknown controller '{n}'; closest: {near} (valid: {list(CONTROLLERS)})")
    if not names:
        raise ValueError(f"--compare names no controller; valid: {list(CONTROLLERS)}")
    return [CONTROLLERS[n] for n in dict.fromkeys(names)]


def _cells(recs: list[dict]) -> list[str]:
    return [_mean(recs, key, spec) for key, spec in METRICS]


def comparison_table(recs: list[dict], controllers: list[Controller]) -> str:
    """The Table-3-shaped markdown table of ``recs`` (records with a ``controller`` key): per type and
    controller our means over runs, speeds, axes and starts (standing | walking: dr [m], dtheta [deg],
    dr_dot [m/s], dtheta_dot [rad/s]), falls/starts and the torso height, then the paper's row in italics;
    "n/a" where a controller is not run in that state, "-" where every run fell before scoring."""
    head = ("| Type | Controller | dr [m] | dtheta [deg] | dr_dot [m/s] | dtheta_dot [rad/s] "
            "| dr [m] | dtheta [deg] | dr_dot [m/s] | dtheta_dot [rad/s] | falls/starts (approach) "
            "| torso h mean / min [m] |")
    lines = [head, "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for suite, label in TYPES:
        for c in controllers:
            rs = [r for r in recs if r["suite"] == suite and r["controller"] == c.name]
            if not rs:
                continue
            cells = []
            for state in ("standing", "walking"):
                part = [r for r in rs if r["state"] == state]
                cells += _cells(part) if part else ["n/a"] * len(METRICS)
            lines.append(f"| {label} | {c.label} | " + " | ".join(cells) + f" | {_falls(rs)} | {_height(rs)} |")
            paper = [PAPER_TABLE3.get((suite, c.paper_row, state)) for state in ("standing", "walking")]
            values = [format(v, spec) for row in paper for v, (_, spec) in zip(row or (None,) * 4, METRICS)
                      if v is not None]
            if values:
                lines.append(f"| | *paper: {c.paper_row}* | " + " | ".join(f"*{v}*" for v in values) + " | | |")
    return ("Standing: columns 3-6, walking: columns 7-10 (means over runs, speeds, axes and starts; "
            "the paper's rows in italics).\n\n" + "\n".join(lines) + "\n")
