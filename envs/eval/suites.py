"""The evaluation suites as lists of runs, and the commander that drives them in the env
(docs/design.md, "Evaluation protocol").

Every run is one env of a batch; ``with_starts`` repeats each run from K initial states (``Run.start``),
one env each. A run starts with an approach: the EE moves from its pose after the
reset to the run's first pose in ``APPROACH_S`` (lerp / slerp), holds it for ``SETTLE_S``, then follows
the run; only that last phase is scored. Standing runs command zero base velocity; walking runs the
base command ``WALK_COMMAND`` (inside the training range).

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
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, replace

import numpy as np
import torch

from deploy import trajectories as tr
from deploy.trajectories import APPROACH_S, SETTLE_S  # shared with the deployment loop

from .. import lie
from ..mdp.commands.ee_trajectory import reference_orientation

WALK_COMMAND = (0.2, 0.0, 0.0)  # (v_x [m/s], v_y [m/s], w_z [rad/s])
CHICKEN_SPEED = 0.2  # [m/s]
CHICKEN_SWITCH_S = 3.0  # [s]
CHICKEN_DURATION_S = 12.0
GAIT_DURATION_S = 10.0
HOLD_POINT = (0.6, 0.0, 0.3)  # [m] in T: the EE pose held by the gait-transfer run

SUITES = ("linear", "circle", "semicircle", "workspace_sweep", "rotation", "turning_line", "chicken_head",
          "gait_transfer")
STATES = ("standing", "walking")


@dataclass
class Run:
    suite: str
    state: str  # "standing" | "walking"
    speed: float  # [m/s] EE speed along a Path (base speed for chicken_head; a PosePath's playback rate)
    path: tr.Path | tr.PosePath | None  # None: the EE holds a pose (world-fixed for chicken_head, T-fixed for
    #                                     the gait)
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
        if self.suite == "chicken_head":
            if t < 0:
                return (0.0, 0.0, 0.0)
            sign = 1.0 if int(t // CHICKEN_SWITCH_S) % 2 == 0 else -1.0
            return (sign * self.speed, 0.0, 0.0)
        return WALK_COMMAND if self.state == "walking" else (0.0, 0.0, 0.0)


def _path_runs(suite: str, paths, speeds, states) -> list[Run]:
    return [Run(suite, state, v, p, p.duration(v)) for state in states for v in speeds for p in paths]


def _check_names(kind: str, names, valid) -> None:
    """A ValueError naming the unknown names, the closest valid ones and all valid ones."""
    unknown = [n for n in names if n not in valid]
    if unknown or not names:
        close = sorted({c for n in unknown for c in difflib.get_close_matches(n, valid, n=2)})
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise ValueError(f"unknown evaluation {kind}(s) {unknown or list(names)}{hint}; valid: {', '.join(valid)}")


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


def build_runs(suites, states=STATES, paths=()) -> list[Run]:
    """The runs of the named suites and states, and of own ``paths`` (``PosePath``s, suite "path"); unknown
    names are an error naming the closest valid ones."""
    if suites or not paths:
        _check_names("suite", suites, SUITES)
    _check_names("state", states, STATES)
    runs = []
    for suite in suites:
        if suite == "linear":
            runs += _path_runs(suite, [tr.linear(a) for a in range(3)], (0.05, 0.1), states)
        elif suite == "circle":
            runs += _path_runs(suite, [tr.circle()], (0.05, 0.1, 0.2), states)
        elif suite == "semicircle":
            runs += _path_runs(suite, [tr.semicircle()], (0.1, 0.2), states)
        elif suite == "workspace_sweep":
            runs += _path_runs(suite, [tr.workspace_sweep()], (0.2,), states)
        elif suite == "rotation":
            runs += _path_runs(suite, [tr.rotation(a) for a in range(3)], (1.0,), states)
        elif suite == "turning_line":
            runs += _path_runs(suite, [tr.turning_line()], (1.0,), states)
        elif suite == "chicken_head":
            runs.append(Run(suite, "walking", CHICKEN_SPEED, None, CHICKEN_DURATION_S))
        elif suite == "gait_transfer":
            runs.append(Run(suite, "walking", WALK_COMMAND[0], None, GAIT_DURATION_S, gait="trot"))
    return runs + _path_runs("path", list(paths), (1.0,), states)


class Commander:
    """The env's external EE trajectory for a batch of runs (one per env), and their base commands."""

    def __init__(self, runs: list[Run], dt: float, device: torch.device):
        self.runs, self.dt, self.device = runs, dt, device
        n = len(runs)
        self.start_pos = torch.zeros(n, 3, device=device)
        self.start_quat = torch.zeros(n, 4, device=device)
        self.world_pos = torch.zeros(n, 3, device=device)  # chicken-head targets
        self.world_quat = torch.zeros(n, 4, device=device)
        self.anchor_origin = torch.zeros(n, 3, device=device)  # T of each env when the scored phase started
        self.anchor_yaw = torch.zeros(n, 4, device=device)
        self.anchor_yaw[:, 0] = 1.0
        self.anchored = torch.zeros(n, dtype=torch.bool, device=device)
        self.first_pos = torch.stack([self._first(r) for r in runs]).to(device)
        self.first_quat = reference_orientation(self.first_pos)
        for i, run in enumerate(runs):  # timed pose paths carry their own orientations
            if isinstance(run.path, tr.PosePath):
                self.first_quat[i] = torch.as_tensor(run.path.pose(0.0, run.speed)[1], dtype=torch.float32)
        groups: dict[tuple[int, float], list[int]] = {}
        for i, run in enumerate(runs):
            if run.path is not None:
                groups.setdefault((id(run.path), run.speed), []).append(i)
        self._path_groups = [(runs[ids[0]].path, speed, torch.tensor(ids, device=device))
                             for (_, speed), ids in groups.items()]
        self._chicken = torch.tensor([i for i, r in enumerate(runs) if r.suite == "chicken_head"],
                                     dtype=torch.long, device=device)

    @staticmethod
    def _first(run: Run) -> torch.Tensor:
        first = run.path.pose(0.0, run.speed)[0] if run.path is not None else HOLD_POINT
        return torch.tensor(first, dtype=torch.float32)

    def begin(self, ee_pos_t: torch.Tensor, ee_quat_t: torch.Tensor) -> None:
        """Record the EE poses the approach starts from (after the reset)."""
        self.start_pos, self.start_quat = ee_pos_t.clone(), ee_quat_t.clone()

    def desired(self, time: torch.Tensor, robot=None) -> tuple[torch.Tensor, torch.Tensor]:
        """Desired EE pose in T (N, 3), (N, 4) at env time ``time`` (N,)."""
        t_run = time - (APPROACH_S + SETTLE_S)
        alpha = (time / APPROACH_S).clamp(0.0, 1.0)
        pos = self.start_pos + alpha.unsqueeze(-1) * (self.first_pos - self.start_pos)
        quat = lie.slerp(self.start_quat, self.first_quat, alpha)
        pos, quat = pos.clone(), quat.clone()
        on_path = t_run >= 0
        if robot is not None and bool((on_path & ~self.anchored).any()):
            self.anchor(on_path & ~self.anchored, robot)
        for path, speed, envs in self._path_groups:  # every env of one path and speed at once
            ids = envs[on_path[envs]]
            if not len(ids):
                continue
            t = t_run[ids].cpu().numpy().astype(np.float64)
            if isinstance(path, tr.PosePath):
                p, q = (torch.as_tensor(x, dtype=torch.float32, device=self.device) for x in path.pose(t, speed))
                if path.frame == "world":  # the anchored frame -> world -> the current T
                    yaw = self.anchor_yaw[ids]
                    p, q = self.anchor_origin[ids] + lie.quat_apply(yaw, p), lie.quat_mul(yaw, q)
                    p, q = self._world_to_task(ids, robot, p, q)
                pos[ids], quat[ids] = p, q
            else:  # the reference orientation, in torch (the same function as the training commands)
                p = torch.as_tensor(path.at(speed * t), dtype=torch.float32, device=self.device)
                pos[ids], quat[ids] = p, reference_orientation(p)
        ids = self._chicken[on_path[self._chicken]]
        if len(ids):
            pos[ids], quat[ids] = self._world_to_task(ids, robot, self.world_pos[ids], self.world_quat[ids])
        return pos, quat

    @staticmethod
    def _world_to_task(ids: torch.Tensor, robot, pos_w: torch.Tensor, quat_w: torch.Tensor):
        """World poses of envs ``ids`` expressed in their current task frames:
        r_T = R_yaw^T (r_W - o_T),  q_T = q_yaw^-1 q_W."""
        if robot is None:
            raise ValueError("world-frame targets need the robot state (Commander.desired(time, robot))")
        yaw = robot.yaw_quat_w[ids]
        pos = lie.quat_apply_inv(yaw, pos_w - robot.task_origin_w[ids])
        return pos, lie.quat_mul(lie.quat_conj(yaw), quat_w)

    def anchor(self, envs: torch.Tensor, robot) -> None:
        """Anchor the world frame of ``envs`` (N,) bool at their T now -- called by ``desired`` the first time
        an env's time reaches the scored phase, i.e. for the first command of that phase (the env asks for
        the next step's waypoint, so this is where the robot stands when the phase starts): world-frame paths
        are fixed there, and the chicken-head runs hold their desired pose in T (the hold point) in the world."""
        ids = envs.nonzero().squeeze(-1)
        self.anchor_origin[ids], self.anchor_yaw[ids] = robot.task_origin_w[ids], robot.yaw_quat_w[ids]
        self.anchored[ids] = True
        yaw = self.anchor_yaw[ids]
        self.world_pos[ids] = self.anchor_origin[ids] + lie.quat_apply(yaw, self.first_pos[ids])
        self.world_quat[ids] = lie.quat_mul(yaw, self.first_quat[ids])

    def __call__(self, time: torch.Tensor, robot=None):
        """The env's ``external`` trajectory: next waypoint and goal pose, in T."""
        pos, quat = self.desired(time, robot)
        return pos, quat, pos, quat

    def base_commands(self, time: torch.Tensor) -> torch.Tensor:
        t_run = (time - (APPROACH_S + SETTLE_S)).tolist()
        return torch.tensor([r.base_command(t) for r, t in zip(self.runs, t_run)], device=self.device)
