"""Perturbations of an evaluation and the robustness table (``play.py --perturb`` / ``--robustness``).

A perturbation is written ``key=value,key=value`` and becomes overrides of the env's own settings, so a
training config can ask for the same thing:

    push=P          a horizontal push of the torso, a velocity change of P m/s in a random direction,
    every=S           every S s (default 3; first push S s after the start)     env.randomization.push_*
    push_obs=0        ... without the privileged push observation (default 1)   env.observations.push_report_s
    friction=MU     foot-ground friction MU (nominal 0.8)                       env.randomization.foot_friction
    payload=M       M kg at the EE flange, with its weight (the arm's gravity   env.randomization.ee_mass
                    compensation never cancels a payload: robots.spec)
    latency=K       joint targets reach the drives K control steps late         env.actions.latency_steps
    latency_sub=S   ... and S physics substeps late (< decimation)              env.actions.latency_substeps
    latency_ms=T    T ms late, in the task's control steps and substeps        both (rounded to a substep)
    noise=X         the student observation noise at X times its ranges        env.observations.noise*

The randomization-based keys switch the randomizer on with every other range at its nominal value (null
friction = the model's, zero masses, forces and pushes, no extra latency), which simulates exactly what the unperturbed
evaluation does (``tests/envs/eval/test_perturb.py``).

The robustness table runs ``ROBUSTNESS_SUITE`` under the ``STANDARD`` set and unperturbed, from the same
starts, and reports each perturbation's errors, posture and falls next to the baseline's, with the paired
change of dr per start.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

import numpy as np

from deploy.suites import Run, build_runs

from .report import _falls, _height, _spread

KEYS = {  # key: (type, lower bound, lower bound included, upper bound (included), meaning); the upper bounds are
    # what a robot of this size could meet (a 5 m/s push, a 20 kg payload, 1 s of latency), not limits of the code
    "push": (float, 0.0, True, 5.0, "push size [m/s]"),
    "every": (float, 0.0, False, 1000.0, "push interval [s]"),
    "push_obs": (int, 0, True, 1, "0 hides the push from the privileged observation"),
    "friction": (float, 0.0, False, 3.0, "foot-ground friction"),
    "payload": (float, 0.0, True, 20.0, "EE payload [kg]"),
    "latency": (int, 0, True, 50, "action latency [control steps]"),
    "latency_sub": (int, 0, True, 100, "action latency [physics substeps]"),
    "latency_ms": (float, 0.0, True, 1000.0, "action latency [ms]"),
    "noise": (float, 0.0, True, 20.0, "observation noise [x the student ranges]"),
}
DEFAULT_PUSH_EVERY = 3.0  # [s]
STANDARD = ("push=0.3,every=3", "push=0.3,every=3,push_obs=0", "push=0.5,every=3", "push=1,every=3",
            "friction=0.4", "payload=1.5", "latency=1", "latency_ms=10", "noise=1")  # 10 ms: half a control step,
# whatever the physics step; push=0.5, push=1 and latency=1 are the walk-and-reach targets' (envs.eval.targets)
ROBUSTNESS_SUITE = ("linear", 0.1)  # the 30 cm lines along x, y, z of T at 0.1 m/s: 10 s per run
NOMINAL_RANDOMIZATION = ("enabled=true", "foot_friction=null", "foot_dynamic_friction=null",
                         "torso_mass_delta=[0.0, 0.0]", "ee_mass=[0.0, 0.0]", "torso_force=0.0", "torso_torque=0.0",
                         "ee_force=0.0", "push_lin_vel=0.0", "push_ang_vel=0.0", "push_lin_speed=null",
                         "push_interval_range=[1.0e9, 1.0e9]", "latency_steps=null")  # a training config's
# extra random latency (env.randomization.latency_steps) is off too: latency is a perturbation of its own


@dataclass(frozen=True)
class Perturbation:
    """Parsed ``key=value`` pairs (``parse``); ``name`` is the canonical spelling, "none" when empty."""

    values: tuple[tuple[str, float], ...] = ()

    @property
    def name(self) -> str:
        return ",".join(f"{k}={v:g}" for k, v in self.values) or "none"

    def get(self, key: str, default=None):
        return dict(self.values).get(key, default)

    def overrides(self, timestep: float | None = None, decimation: int | None = None) -> list[str]:
        """The env config overrides that simulate this perturbation (after the evaluation's own); ``latency_ms``
        needs the task's physics ``timestep`` [s] and ``decimation`` (substeps per control step)."""
        v = dict(self.values)
        out = []
        if "latency_ms" in v:
            if timestep is None or decimation is None:
                raise ValueError(f"perturbation '{self.name}': latency_ms needs the task's timestep and decimation")
            if {"latency", "latency_sub"} & set(v):
                raise ValueError(f"perturbation '{self.name}': give latency_ms or latency / latency_sub, not both")
            # T ms = k control steps + s substeps of the task's physics
            v["latency"], v["latency_sub"] = divmod(round(v["latency_ms"] / 1000.0 / timestep), decimation)
        if {"push", "friction", "payload"} & set(v):
            out += [f"env.randomization.{o}" for o in NOMINAL_RANDOMIZATION]
        if "push" in v:
            every = v.get("every", DEFAULT_PUSH_EVERY)
            out += [f"env.randomization.push_lin_speed={v['push']}", f"env.randomization.push_interval_range=[{every}, {every}]"]
            if not v.get("push_obs", 1):
                out.append("env.observations.push_report_s=0.0")
        if "friction" in v:
            out.append(f"env.randomization.foot_friction=[{v['friction']}, {v['friction']}]")
        if "payload" in v:
            out.append(f"env.randomization.ee_mass=[{v['payload']}, {v['payload']}]")
        if "latency" in v:
            out.append(f"env.actions.latency_steps={int(v['latency'])}")
        if "latency_sub" in v:
            out.append(f"env.actions.latency_substeps={int(v['latency_sub'])}")
        if "noise" in v:
            out += ["env.observations.noise=true", f"env.observations.noise_scale={v['noise']}"]
        return out


def parse(spec: str) -> Perturbation:
    """``"push=0.5,every=3"`` -> a Perturbation; "" or "none" -> none. A ValueError names what is wrong:
    an unknown key (with the closest valid ones), a bad value, or a push option without a push."""
    if spec.strip() in ("", "none"):
        return Perturbation()
    values = {}
    for item in spec.split(","):
        key, sep, text = (s.strip() for s in item.partition("="))
        if key not in KEYS:
            close = difflib.get_close_matches(key, KEYS, n=2)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise ValueError(f"perturbation '{spec}': unknown key '{key}'{hint}; valid: {', '.join(KEYS)}")
        kind, low, inclusive, high, meaning = KEYS[key]
        try:
            value = kind(text) if sep else None
        except ValueError:
            value = None
        out = value is not None and (value < low or (value == low and not inclusive) or value > high)
        if value is None or out or not math.isfinite(value):
            rule = "0 or 1" if key == "push_obs" else f"{'an integer' if kind is int else 'a number'} in " \
                   f"{'[' if inclusive else '('}{low}, {high}]"
            raise ValueError(f"perturbation '{spec}': {key} ({meaning}) must be {rule}, got '{text}'")
        if key in values:
            raise ValueError(f"perturbation '{spec}': {key} given twice")
        values[key] = value
    if ({"every", "push_obs"} & set(values)) and "push" not in values:
        raise ValueError(f"perturbation '{spec}': every / push_obs need a push (push=<m/s>)")
    return Perturbation(tuple((k, values[k]) for k in KEYS if k in values))


def robustness_runs(states) -> list[Run]:
    """The runs every perturbation of the robustness table is measured on (``ROBUSTNESS_SUITE``)."""
    suite, speed = ROBUSTNESS_SUITE
    return [r for r in build_runs([suite], states) if r.speed == speed]


def _paired_change(base: list[dict], recs: list[dict]) -> str:
    """Mean ± std over the starts scored in both of dr(perturbed) - dr(baseline), matched by run and start."""
    ref = {(r["name"], r["start"]): r["dr"] for r in base if r.get("dr") is not None}
    diffs = [r["dr"] - ref[(r["name"], r["start"])] for r in recs
             if r.get("dr") is not None and (r["name"], r["start"]) in ref]
    return f"{np.mean(diffs):+.4f} ± {np.std(diffs):.4f}" if diffs else "-"


def robustness_table(recs: list[dict]) -> str:
    """One row per perturbation (records carry ``perturbation``; "none" is the baseline, first): mean ± std
    over runs and starts, torso height, falls/starts, and the paired change of dr against the baseline."""
    order = list(dict.fromkeys(r["perturbation"] for r in recs))
    order.sort(key=lambda name: name != "none")
    base = [r for r in recs if r["perturbation"] == "none"]
    lines = ["| perturbation | dr [m] | dtheta [deg] | dr_dot [m/s] | torso h mean / min [m] | falls/starts (approach) "
             "| dr change vs none [m] |", "|---|---|---|---|---|---|---|"]
    for name in order:
        rs = [r for r in recs if r["perturbation"] == name]
        change = _paired_change(base, rs) if name != "none" else "-"
        lines.append(f"| {name} | {_spread(rs, 'dr', '.4f')} | {_spread(rs, 'dtheta', '.2f')} | "
                     f"{_spread(rs, 'dr_dot', '.4f')} | {_height(rs)} | {_falls(rs)} | {change} |")
    return "\n".join(lines) + "\n"
