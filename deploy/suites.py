"""The evaluation suites (docs/design.md, "Evaluation protocol"): one table (``SUITES``) that the env rollout (``envs.eval``) and the
torch-free deploy loop (``deploy.sim_loop``) both read, and the runs built from it.

Every run is one env of a batch; ``with_starts`` repeats each run from K initial states (``Run.start``),
one env each. A run starts with an approach: the EE moves from its pose after the reset to the run's first
pose in ``APPROACH_S`` (lerp / slerp), holds it for ``SETTLE_S``, then follows the run; only that last phase
is scored (``deploy.commander``). Standing runs command zero base velocity; walking runs the base command
``WALK_COMMAND`` (inside the training range).

    linear           30 cm along x, y and z of T at 0.05 and 0.1 m/s              standing, walking
    circle           r 0.2 m in YZ in front of the robot at 0.05, 0.1, 0.2 m/s     standing, walking
    semicircle       r 0.6 m around the robot at 0.1, 0.2 m/s                     standing, walking
    workspace_sweep  semicircles r 0.5 / 0.7 m at heights 0.15 / 0.45 m, 0.2 m/s   standing, walking
    rotation         the EE held still, turning +-45 deg about x, y and z of T      standing, walking
    turning_line     30 cm along y of T at 0.05 m/s while turning +-30 deg about x  standing, walking
    (own paths)      ``PosePath`` files (``play.py --path``): suite "path"          standing, walking
                     (task frame: moving with the robot; world frame: fixed where the scored phase starts)
    chicken_head     base command x -> +-0.2 m/s (3 s each) while the EE holds its world pose
    gait_transfer    a trot commanded (to a static-walk policy) at 0.2 m/s, EE held in front

A suite is one entry of ``SUITES``: its paths (``deploy.trajectories``; a ``Path`` carries the reference
orientation, a ``PosePath`` its own) and speeds, or, without paths, the pose the EE holds and for how long;
its label is its row in the tables (``envs.eval.report``). The deploy loop runs the suites with paths.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from dataclasses import dataclass, replace

from . import trajectories as tr
from .trajectories import APPROACH_S, SETTLE_S

STATES = ("standing", "walking")
WALK_COMMAND = (0.2, 0.0, 0.0)  # (v_x [m/s], v_y [m/s], w_z [rad/s])
CHICKEN_SPEED = 0.2  # [m/s]
CHICKEN_SWITCH_S = 3.0  # [s]
HOLD_POINT = (0.6, 0.0, 0.3)  # [m] in T: the EE position held by the suites without paths
OWN_PATHS = "path"  # the suite of the paths a user gives (``play.py --path``)


def state_command(run: "Run", t: float) -> tuple[float, float, float]:
    """The base command of the run's state: ``WALK_COMMAND`` walking, zero standing (the approach too)."""
    return WALK_COMMAND if run.state == "walking" else (0.0, 0.0, 0.0)


def alternating_x(run: "Run", t: float) -> tuple[float, float, float]:
    """Zero until the scored phase, then +-``run.speed`` along x, switching every ``CHICKEN_SWITCH_S``."""
    if t < 0:
        return (0.0, 0.0, 0.0)
    sign = 1.0 if int(t // CHICKEN_SWITCH_S) % 2 == 0 else -1.0
    return (sign * run.speed, 0.0, 0.0)


@dataclass(frozen=True)
class Suite:
    label: str  # its row in the tables (the paper's tables 1 and 3)
    paths: tuple = ()  # the EE paths, each run at every speed; none: the EE holds ``HOLD_POINT``
    speeds: tuple[float, ...] = (1.0,)  # [m/s] along a Path, a PosePath's playback rate; a held pose's base speed
    states: tuple[str, ...] | None = None  # the states it always runs in; None: those asked for
    duration: float = 0.0  # [s] scored phase of a held pose
    hold: str = "task"  # a held pose is fixed in "task" (T) or "world" (where the scored phase starts)
    gait: str | None = None  # None: the gait the task trains with (cfg env.commands.gait.gait)
    base_command: Callable[["Run", float], tuple[float, float, float]] = state_command  # at scored time t


SUITES: dict[str, Suite] = {
    "linear": Suite("Linear", tuple(tr.linear(a) for a in range(3)), (0.05, 0.1)),
    "circle": Suite("Circular", (tr.circle(),), (0.05, 0.1, 0.2)),
    "semicircle": Suite("Semicircular", (tr.semicircle(),), (0.1, 0.2)),
    "workspace_sweep": Suite("Workspace sweep", (tr.workspace_sweep(),), (0.2,)),
    "rotation": Suite("Pure rotation", tuple(tr.rotation(a) for a in range(3)), (1.0,)),
    "turning_line": Suite("Turning line", (tr.turning_line(),), (1.0,)),
    "chicken_head": Suite("Chicken head", speeds=(CHICKEN_SPEED,), states=("walking",), duration=12.0, hold="world",
                          base_command=alternating_x),
    "gait_transfer": Suite("Gait transfer (trot)", speeds=(WALK_COMMAND[0],), states=("walking",), duration=10.0,
                           gait="trot"),
}
OWN_PATH_SUITE = Suite("Own path")


def suite_of(name: str) -> Suite:
    return OWN_PATH_SUITE if name == OWN_PATHS else SUITES[name]


def table_rows() -> list[tuple[str, str]]:
    """(suite, label) in the order of the tables: the path suites, own paths, then the held poses."""
    return ([(n, s.label) for n, s in SUITES.items() if s.paths] + [(OWN_PATHS, OWN_PATH_SUITE.label)]
            + [(n, s.label) for n, s in SUITES.items() if not s.paths])


def path_suites() -> list[str]:
    return [n for n, s in SUITES.items() if s.paths]


@dataclass
class Run:
    suite: str
    state: str  # "standing" | "walking"
    speed: float  # [m/s] EE speed along a Path (base speed for chicken_head; a PosePath's playback rate)
    path: tr.Path | tr.PosePath | None  # None: the EE holds its suite's pose
    duration: float  # [s] scored phase
    gait: str | None = None  # None: the gait the task trains with (cfg env.commands.gait.gait)
    start: int = 0  # which of the evaluation's random initial states the run starts from

    @property
    def name(self) -> str:
        label = self.path.name if self.path is not None else self.suite
        return f"{label}_{self.state}_{self.speed:g}"

    @property
    def total_duration(self) -> float:
        return APPROACH_S + SETTLE_S + self.duration

    def base_command(self, t: float) -> tuple[float, float, float]:
        """Base velocity command at scored-phase time t (< 0 during the approach)."""
        return suite_of(self.suite).base_command(self, t)


def _check_names(kind: str, names, valid) -> None:
    """A ValueError naming the unknown names, the closest valid ones and all valid ones."""
    unknown = [n for n in names if n not in valid]
    if unknown or not names:
        close = sorted({c for n in unknown for c in difflib.get_close_matches(n, valid, n=2)})
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise ValueError(f"unknown evaluation {kind}(s) {unknown or list(names)}{hint}; valid: {', '.join(valid)}")


def _suite_runs(name: str, suite: Suite, states) -> list[Run]:
    states = suite.states or states
    if not suite.paths:
        return [Run(name, state, v, None, suite.duration, suite.gait) for state in states for v in suite.speeds]
    return [Run(name, state, v, p, p.duration(v), suite.gait) for state in states for v in suite.speeds
            for p in suite.paths]


def build_runs(suites, states=STATES, paths=()) -> list[Run]:
    """The runs of the named suites and states, and of own ``paths`` (``PosePath``s, suite "path"); unknown
    names are an error naming the closest valid ones."""
    if suites or not paths:
        _check_names("suite", suites, list(SUITES))
    _check_names("state", states, STATES)
    runs = [run for name in suites for run in _suite_runs(name, SUITES[name], states)]
    if paths:
        runs += _suite_runs(OWN_PATHS, replace(OWN_PATH_SUITE, paths=tuple(paths)), states)
    return runs


def with_starts(runs: list[Run], starts: int) -> list[Run]:
    """Every run repeated from ``starts`` initial states (start k is the same state for every run)."""
    if starts < 1:
        raise ValueError(f"starts must be >= 1, got {starts}")
    return [replace(r, start=k) for r in runs for k in range(starts)]


def duration_batches(runs: list[Run], ratio: float = 0.75) -> list[list[Run]]:
    """``runs`` (one gait) in rollout batches of similar length, longest first: a batch steps every env until
    its longest run ends, so a run joins the current batch only if it lasts at least ``ratio`` of that
    batch's longest (the steps spent on ended runs stay under 1 - ratio of a batch's). The order of runs of
    equal duration is kept."""
    ordered = sorted(runs, key=lambda r: -r.total_duration)  # stable: equal durations keep their order
    batches: list[list[Run]] = []
    for run in ordered:
        if batches and run.total_duration >= ratio * batches[-1][0].total_duration:
            batches[-1].append(run)
        else:
            batches.append([run])
    return batches
