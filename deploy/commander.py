"""The desired EE pose of every evaluation run over time -- approach, settle, then the run -- and its base
command: the one commander of the env rollout (batched torch, ``envs.eval.rollout``) and the deploy loop
(numpy, one run, ``deploy.sim_loop``), written in ``deploy.arrays``' operations.

For env time t (since the reset) and t_run = t - APPROACH_S - SETTLE_S:
    t_run < 0    approach: r = r_0 + a (r_1 - r_0), q = slerp(q_0, q_1, a), a = clip(t / APPROACH_S, 0, 1), from
                 the pose after the reset (``begin``) to the run's first pose (r_1, q_1), then held (settle)
    t_run >= 0   the run: a path's pose at t_run (a ``Path`` with the reference orientation, a ``PosePath`` its
                 own); a held pose stays at its first pose in T, or in the world (``Suite.hold``)
World-fixed targets (world-frame ``PosePath``s, world holds) are anchored at the task frame T where the robot
stands for the first command of the scored phase and expressed in the current T:
    r_T = R_yaw^T (r_W - o_T),  q_T = q_yaw^-1 q_W.
The robot's frames come from ``frames``: anything with ``yaw_quat_w`` (N, 4) and ``task_origin_w`` (N, 3)
(the env's robot state, the deploy loop's ``Frames``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import trajectories as tr
from .arrays import NUMPY
from .suites import APPROACH_S, HOLD_POINT, SETTLE_S, Run, suite_of


class Frames(NamedTuple):
    yaw_quat_w: np.ndarray  # (N, 4) the torso's heading
    task_origin_w: np.ndarray  # (N, 3) [m] the origin of T in the world


def _first_point(run: Run):
    return run.path.pose(0.0, run.speed)[0] if run.path is not None else np.array(HOLD_POINT)


class Commander:
    """The desired EE poses (in T) of a batch of runs, one per env, and their base commands."""

    def __init__(self, runs: list[Run], ops=NUMPY):
        self.runs, self.ops = runs, ops
        n = len(runs)
        self.start_pos, self.start_quat = ops.zeros((n, 3)), ops.zeros((n, 4))
        self.world_pos, self.world_quat = ops.zeros((n, 3)), ops.zeros((n, 4))  # world-held targets
        self.anchor_origin, self.anchor_yaw = ops.zeros((n, 3)), ops.zeros((n, 4))  # T when the scored phase began
        self.anchor_yaw[:, 0] = 1.0
        self.anchored = ops.zeros((n,), boolean=True)
        self.first_pos = ops.stack([ops.asarray(_first_point(r)) for r in runs])
        self.first_quat = ops.reference_orientation(self.first_pos)
        for i, run in enumerate(runs):  # timed pose paths carry their own orientations
            if isinstance(run.path, tr.PosePath):
                self.first_quat[i] = ops.asarray(run.path.pose(0.0, run.speed)[1])
        groups: dict[tuple[int, float], list[int]] = {}
        for i, run in enumerate(runs):
            if run.path is not None:
                groups.setdefault((id(run.path), run.speed), []).append(i)
        self._path_groups = [(runs[ids[0]].path, speed, ops.index(ids)) for (_, speed), ids in groups.items()]
        self._world_held = ops.index([i for i, r in enumerate(runs)
                                      if r.path is None and suite_of(r.suite).hold == "world"])

    def begin(self, ee_pos_t, ee_quat_t) -> None:
        """Record the EE poses the approach starts from (after the reset)."""
        self.start_pos, self.start_quat = self.ops.copy(ee_pos_t), self.ops.copy(ee_quat_t)

    def desired(self, time, frames=None):
        """Desired EE pose in T (N, 3), (N, 4) at env time ``time`` (N,)."""
        ops, lie = self.ops, self.ops.lie
        t_run = time - (APPROACH_S + SETTLE_S)
        alpha = ops.clip(time / APPROACH_S, 0.0, 1.0)
        pos = self.start_pos + alpha[..., None] * (self.first_pos - self.start_pos)
        quat = lie.slerp(self.start_quat, self.first_quat, alpha)
        on_path = t_run >= 0
        if frames is not None and bool((on_path & ~self.anchored).any()):
            self.anchor(on_path & ~self.anchored, frames)
        for path, speed, envs in self._path_groups:  # every env of one path and speed at once
            ids = envs[on_path[envs]]
            if not len(ids):
                continue
            t = ops.to_numpy(t_run[ids])
            if isinstance(path, tr.PosePath):
                p, q = (ops.asarray(x) for x in path.pose(t, speed))
                if path.frame == "world":  # the anchored frame -> world -> the current T
                    yaw = self.anchor_yaw[ids]
                    p, q = self.anchor_origin[ids] + lie.quat_apply(yaw, p), lie.quat_mul(yaw, q)
                    p, q = self._world_to_task(ids, frames, p, q)
                pos[ids], quat[ids] = p, q
            else:  # the reference orientation (in the env: the same function as the training commands)
                p = ops.asarray(path.at(speed * t))
                pos[ids], quat[ids] = p, ops.reference_orientation(p)
        ids = self._world_held[on_path[self._world_held]]
        if len(ids):
            pos[ids], quat[ids] = self._world_to_task(ids, frames, self.world_pos[ids], self.world_quat[ids])
        return pos, quat

    def _world_to_task(self, ids, frames, pos_w, quat_w):
        """World poses of envs ``ids`` expressed in their current task frames."""
        if frames is None:
            raise ValueError("world-frame targets need the robot state (Commander.desired(time, frames))")
        lie, yaw = self.ops.lie, frames.yaw_quat_w[ids]
        pos = lie.quat_apply_inv(yaw, pos_w - frames.task_origin_w[ids])
        return pos, lie.quat_mul(lie.quat_conj(yaw), quat_w)

    def anchor(self, envs, frames) -> None:
        """Anchor the world frame of ``envs`` (N,) bool at their T now -- called by ``desired`` the first time
        an env's time reaches the scored phase, i.e. for the first command of that phase (the env asks for
        the next step's waypoint, so this is where the robot stands when the phase starts): world-frame paths
        are fixed there, and the world-held runs hold their desired pose in T (the hold point) in the world."""
        lie, ids = self.ops.lie, self.ops.nonzero(envs)
        self.anchor_origin[ids], self.anchor_yaw[ids] = frames.task_origin_w[ids], frames.yaw_quat_w[ids]
        self.anchored[ids] = True
        yaw = self.anchor_yaw[ids]
        self.world_pos[ids] = self.anchor_origin[ids] + lie.quat_apply(yaw, self.first_pos[ids])
        self.world_quat[ids] = lie.quat_mul(yaw, self.first_quat[ids])

    def __call__(self, time, robot=None):
        """The env's ``external`` trajectory: next waypoint and goal pose, in T."""
        pos, quat = self.desired(time, robot)
        return pos, quat, pos, quat

    def base_commands(self, time):
        """(N, 3) base velocity commands (v_x, v_y, w_z) at env time ``time`` (N,)."""
        t_run = (time - (APPROACH_S + SETTLE_S)).tolist()
        return self.ops.asarray([r.base_command(t) for r, t in zip(self.runs, t_run)])
