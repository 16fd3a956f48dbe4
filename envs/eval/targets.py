"""The walk-and-reach targets (docs/design.md, "Walk-and-reach targets"), checked against evaluation outputs:
one row per target with what was measured, the target, the paper's simulation figure and whether it is met
(``None``: not measured).

    ev = Evidence(recs=metrics, robustness=robust, sim_to_sim=deploy_results, student=student_metrics,
                  student_robustness=student_robust, nominal_height=0.538)
    print(targets_table(ev))

Inputs are the records of ``envs.eval.report.records`` (``metrics.json``: the policy's suites), of the
robustness table (``robustness.json``: records with a ``perturbation``), the deploy loop's
``sim_to_sim.json`` (physics label -> records), the student's ``metrics.json`` and the student's robustness
records (``TARGET_PERTURBATIONS`` and none: the push and latency targets hold for the deployed policy too) and
the policy's walking records on the hardest rough terrain level (``rough``).
Every number is a mean over runs and starts of the records it names; "worst" rows take the worst (suite, state)
group or run.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

PUSH = "push=0.5,every=3"  # the perturbations of the push targets (in the standard robustness set),
HARD_PUSH = "push=1,every=3"  # names as envs.eval.perturb.parse spells them (tested)
LATENCY = "latency=1"  # one control step, 20 ms at 50 Hz
TARGET_PERTURBATIONS = (PUSH, HARD_PUSH, LATENCY)  # the perturbations the targets name (the student runs them too)
MIN_SWING_RATIO = 0.75  # each foot's peak swing height against the commanded (envs.eval.report.swing_peak_ratios)
DEPLOY_REFERENCE, DEPLOY_FAST = "400 Hz newton", "1000 Hz newton"  # deploy.sim_loop.Physics labels
PROTOCOL_STARTS = 32  # the evaluation protocol's random starts per path: fewer, and the table says so


@dataclass(frozen=True)
class Evidence:
    recs: list[dict]  # the policy's evaluation records
    robustness: list[dict] = field(default_factory=list)
    sim_to_sim: dict[str, list[dict]] | None = None
    student: list[dict] = field(default_factory=list)
    student_robustness: list[dict] = field(default_factory=list)  # the student's robustness records
    rough: list[dict] = field(default_factory=list)  # the policy's walking records on the hardest rough level
    nominal_height: float | None = None  # the robot description's nominal torso height [m]


@dataclass(frozen=True)
class Row:
    name: str
    target: str
    paper: str
    measured: str  # "-" when not measured
    met: bool | None


def _where(recs: Iterable[dict], **match) -> list[dict]:
    return [r for r in recs if all(r.get(k) == v for k, v in match.items())]


def _mean(recs: list[dict], key: str) -> float | None:
    vals = [r[key] for r in recs if r.get(key) is not None]
    return sum(vals) / len(vals) if vals else None


def _groups(recs: list[dict], *keys: str) -> dict[tuple, list[dict]]:
    out = defaultdict(list)
    for r in recs:
        out[tuple(r[k] for k in keys)].append(r)
    return dict(out)


def _limits(name: str, target: str, paper: str, recs: list[dict], limits: dict[str, tuple[float, str]]) -> Row:
    """A row of means over ``recs`` each at most its limit: ``limits`` key -> (limit, format)."""
    means = {k: _mean(recs, k) for k in limits}
    if any(v is None for v in means.values()):
        return Row(name, target, paper, "-", None)
    text = " / ".join(format(means[k], spec) for k, (_, spec) in limits.items())
    return Row(name, target, paper, text, all(means[k] <= lim for k, (lim, _) in limits.items()))


def tracking_rows(ev: Evidence) -> list[Row]:
    r = ev.recs
    return [
        _limits("walking, linear dr / dtheta", "<= 0.020 m / <= 4 deg", "0.0093 m / 1.99 deg",
                _where(r, suite="linear", state="walking"), {"dr": (0.020, ".4f"), "dtheta": (4.0, ".2f")}),
        _limits("walking, circle dr", "<= 0.025 m", "0.0137 m", _where(r, suite="circle", state="walking"),
                {"dr": (0.025, ".4f")}),
        _limits("standing, linear dr / dtheta", "<= 0.015 m / <= 4 deg", "0.0095 m / 1.61 deg",
                _where(r, suite="linear", state="standing"), {"dr": (0.015, ".4f"), "dtheta": (4.0, ".2f")}),
        _limits("standing, semicircle (r 0.6 m) dr", "<= 0.05 m", "0.048 m",
                _where(r, suite="semicircle", state="standing"), {"dr": (0.05, ".4f")}),
        _limits("workspace sweep dr, standing", "<= 0.04 m", "0.0233 m",
                _where(r, suite="workspace_sweep", state="standing"), {"dr": (0.04, ".4f")}),
        _limits("workspace sweep dr, walking", "<= 0.06 m", "0.0408 m",
                _where(r, suite="workspace_sweep", state="walking"), {"dr": (0.06, ".4f")}),
        _worst_run("pure EE rotations (+-45 deg about each task axis), worst run", "<= 8 deg",
                   _where(r, suite="rotation"), "dtheta", 8.0, ".2f"),
        _worst_group("walking EE velocity error dr_dot (worst walking suite)", "<= 0.10 m/s",
                     "0.056 m/s linear, 0.087 circle", _where(r, state="walking"), "dr_dot", 0.10, ".3f"),
        _limits("chicken head: EE world drift, base +-0.2 m/s", "<= 0.030 m", "0.0156 m",
                _where(r, suite="chicken_head"), {"dr": (0.030, ".4f")}),
        _limits("base velocity tracking while walking", "<= 0.08 m/s", "-", _where(r, state="walking"),
                {"vel_error": (0.08, ".3f")}),
        swing_row(ev), height_row(ev), falls_row("falls, every suite (worst suite), plane", r, 0.01),
    ]


def rough_rows(ev: Evidence) -> list[Row]:
    """Walking linear and circle on the hardest rough level: dr and falls."""
    lines = _where(ev.rough, state="walking")
    name = "rough terrain (hardest level), walking: linear / circle dr"
    dr = {s: _mean(_where(lines, suite=s), "dr") for s in ("linear", "circle")}
    row = (Row(name, "<= 0.03 m each", "-", f"{dr['linear']:.4f} / {dr['circle']:.4f} m",
               max(dr.values()) <= 0.03) if None not in dr.values() else Row(name, "<= 0.03 m each", "-", "-", None))
    return [row, falls_row("rough terrain (hardest level): falls (worst suite)", lines, 0.02)]


def _worst_group(name: str, target: str, paper: str, recs: list[dict], key: str, limit: float, spec: str) -> Row:
    """The (suite, state) group of ``recs`` with the largest mean ``key``."""
    means = {k: _mean(rs, key) for k, rs in _groups(recs, "suite", "state").items()}
    means = {k: v for k, v in means.items() if v is not None}
    if not means:
        return Row(name, target, paper, "-", None)
    worst = max(means, key=means.get)
    return Row(name, target, paper, f"{format(means[worst], spec)} ({' '.join(worst)})", means[worst] <= limit)


def swing_row(ev: Evidence) -> Row:
    """The foot and walking suite (the task's gait) with the lowest mean peak swing height against the commanded
    (``swing_ratio``: per foot, over its complete swings)."""
    name = "gait: each foot's peak swing height / commanded, every walking suite (worst foot)"
    target = f">= {MIN_SWING_RATIO:.0%} every foot"
    per = defaultdict(list)
    for r in _where(ev.recs, state="walking"):
        for foot, ratio in (r.get("swing_ratio") or {}).items():
            if ratio is not None and r["suite"] != "gait_transfer":  # another gait than the trained one
                per[(r["suite"], foot)].append(ratio)
    if not per:
        return Row(name, target, "-", "-", None)
    means = {k: sum(v) / len(v) for k, v in per.items()}
    (suite, foot), worst = min(means.items(), key=lambda kv: kv[1])
    return Row(name, target, "-", f"{worst:.0%} ({foot}, {suite})", worst >= MIN_SWING_RATIO)


def _worst_run(name: str, target: str, recs: list[dict], key: str, limit: float, spec: str) -> Row:
    means = {run: _mean(rs, key) for (run,), rs in _groups(recs, "name").items()}
    means = {k: v for k, v in means.items() if v is not None}
    if not means:
        return Row(name, target, "-", "-", None)
    run = max(means, key=means.get)
    return Row(name, target, "-", f"{format(means[run], spec)} ({run})", means[run] <= limit)


def height_row(ev: Evidence) -> Row:
    """The (suite, state) group whose mean torso height is furthest from the nominal one."""
    name, target = "torso height while tracking (worst suite)", "mean within 0.05 m of nominal"
    groups = {k: _mean(rs, "height_mean") for k, rs in _groups(ev.recs, "suite", "state").items()}
    groups = {k: v for k, v in groups.items() if v is not None}
    if not groups or ev.nominal_height is None:
        return Row(name, target, "-", "-", None)
    worst = max(groups, key=lambda k: abs(groups[k] - ev.nominal_height))
    off = groups[worst] - ev.nominal_height
    return Row(name, target, "-", f"{groups[worst]:.3f} m ({off:+.3f}; {' '.join(worst)})", abs(off) <= 0.05)


def falls_row(name: str, recs: list[dict], limit: float, target: str | None = None) -> Row:
    """The worst (suite, state) group's falls/starts, and the total."""
    groups = _groups(recs, "suite", "state")
    if not groups:
        return Row(name, target or f"<= {limit:.0%} of starts", "-", "-", None)
    rate = {k: sum(r["falls"] for r in rs) / len(rs) for k, rs in groups.items()}
    worst = max(rate, key=rate.get)
    falls, starts = sum(r["falls"] for r in groups[worst]), len(groups[worst])
    total = f"{sum(r['falls'] for r in recs)}/{len(recs)} in all"
    return Row(name, target or f"<= {limit:.0%} of starts", "-", f"{falls}/{starts} ({' '.join(worst)}); {total}",
               all(v <= limit for v in rate.values()))


def robustness_rows(ev: Evidence) -> list[Row]:
    return perturbation_rows(ev.robustness)


def perturbation_rows(recs: list[dict], who: str = "") -> list[Row]:
    """The push rows (falls under ``PUSH`` and ``HARD_PUSH``) and the latency row (mean dr under ``LATENCY`` /
    unperturbed) of the robustness records ``recs``; ``who`` prefixes the names (e.g. "distilled student: ")."""
    rows = []
    for spec, speed, limit in ((PUSH, 0.5, 0.02), (HARD_PUSH, 1.0, 0.05)):
        push, name = _where(recs, perturbation=spec), f"{who}pushes of {speed} m/s every 3 s: falls (worst suite)"
        rows.append(falls_row(name, push, limit) if push else Row(name, f"<= {limit:.0%} of starts", "-", "-", None))
    base, late = _where(recs, perturbation="none"), _where(recs, perturbation=LATENCY)
    dr0, dr1 = _mean(base, "dr"), _mean(late, "dr")
    name = f"{who}20 ms latency (1 control step): dr / unperturbed dr"
    rows.append(Row(name, "<= 1.5x", "-", f"{dr1 / dr0:.2f}x ({dr1:.4f} / {dr0:.4f} m)", dr1 / dr0 <= 1.5)
                if dr0 and dr1 is not None else Row(name, "<= 1.5x", "-", "-", None))
    return rows


def deploy_row(ev: Evidence) -> Row:
    """The torch-free loop at 1 kHz against 400 Hz: the change of the mean dr and dtheta."""
    name = "torch-free deploy loop at 1 kHz vs 400 Hz: change of mean dr / dtheta"
    target = "within 20 %, no more falls"
    results = ev.sim_to_sim or {}
    if DEPLOY_REFERENCE not in results or DEPLOY_FAST not in results:
        return Row(name, target, "-", "-", None)
    ref, fast = results[DEPLOY_REFERENCE], results[DEPLOY_FAST]
    change = {k: _mean(fast, k) / _mean(ref, k) - 1.0 for k in ("dr", "dtheta")
              if _mean(ref, k) and _mean(fast, k) is not None}
    if len(change) < 2:
        return Row(name, target, "-", "-", None)
    falls = [sum(r["falls"] for r in rs) for rs in (ref, fast)]
    ok = max(abs(v) for v in change.values()) <= 0.2 and falls[1] <= falls[0]
    return Row(name, target, "-", f"{change['dr']:+.1%} / {change['dtheta']:+.1%}, falls {falls[1]} vs {falls[0]}", ok)


def student_rows(ev: Evidence) -> list[Row]:
    """The student against the teacher on the (suite, state) groups both were evaluated on, its falls, and the
    push and latency targets under the student's own robustness records."""
    name = "distilled student: dr / dtheta vs the teacher"
    shared = set(_groups(ev.student, "suite", "state")) & set(_groups(ev.recs, "suite", "state"))
    pick = lambda recs: [r for r in recs if (r["suite"], r["state"]) in shared]  # noqa: E731
    student, teacher = pick(ev.student), pick(ev.recs)
    ratios = {k: _mean(student, k) / _mean(teacher, k) for k in ("dr", "dtheta")
              if student and _mean(teacher, k) and _mean(student, k) is not None}
    robust = perturbation_rows(ev.student_robustness, "distilled student: ")
    if len(ratios) < 2:
        return [Row(name, "<= 1.25x each", "-", "-", None),
                Row("distilled student: falls (worst suite)", "<= 1% of starts", "-", "-", None), *robust]
    return [Row(name, "<= 1.25x each", "-", f"{ratios['dr']:.2f}x / {ratios['dtheta']:.2f}x",
                max(ratios.values()) <= 1.25),
            falls_row("distilled student: falls (worst suite)", ev.student, 0.01), *robust]


ROW_BUILDERS: tuple[Callable[[Evidence], list[Row]], ...] = (
    tracking_rows, rough_rows, robustness_rows, lambda ev: [deploy_row(ev)], student_rows)


def target_rows(ev: Evidence) -> list[Row]:
    return [row for build in ROW_BUILDERS for row in build(ev)]


def starts_per_path(recs: list[dict]) -> int | None:
    """The fewest starts any run (path, speed and state) of ``recs`` was evaluated from."""
    counts = [len(rs) for rs in _groups(recs, "name").values()]
    return min(counts) if counts else None


def targets_table(ev: Evidence) -> str:
    rows = target_rows(ev)
    mark = {True: "yes", False: "**no**", None: "not measured"}
    lines = ["| | target | ours | paper | met |", "|---|---|---|---|---|"]
    starts = starts_per_path(ev.recs)
    if starts is not None and starts < PROTOCOL_STARTS:
        lines[:0] = [f"**Not the protocol: {starts} random start(s) per path, it needs >= {PROTOCOL_STARTS} "
                     f"(play.py --starts).**", ""]
    lines += [f"| {r.name} | {r.target} | {r.measured} | {r.paper} | {mark[r.met]} |" for r in rows]
    met = sum(r.met is True for r in rows)
    missing = sum(r.met is None for r in rows)
    lines += ["", f"{met} of {len(rows)} targets met, {len(rows) - met - missing} missed, {missing} not measured"]
    return "\n".join(lines) + "\n"
