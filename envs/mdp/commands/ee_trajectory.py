"""End-effector trajectories and the twist command (docs/design.md, "EE trajectories"), paper sec. 3.2.
Everything in the task frame T.

Goal T_g:
  position: uniform in the ball of radius R around the shoulder, rejecting points inside the torso/hip
            cuboid and points less than ``min_goal_height`` above the ground (z_T = -h_T);
  orientation: reference frame with z along (goal - torso centre) and x along gravity made orthogonal to
            z (Gram-Schmidt), y = z x x; then rotated about its own x, y, z axes by U(+-pi/4) each.
Trajectory from the start pose T_s (the EE pose when it is sampled) over a duration D:
  alpha = clamp(t / D, 0, 1);  r_i = r_s + alpha (r_g - r_s);  theta_i = theta_s boxplus alpha (theta_g boxminus theta_s)
  local trajectories re-plan from the current EE pose every step: alpha = dt / max(D - t, dt).
After the goal is reached it is held for a random time, then the next goal is sampled from the EE pose.
Twist command toward the waypoint of the next control step (the paper's, read by the rewards):
  v_EE = (r_i - r_EE) / dt,   w_EE = (theta_i boxminus theta_EE) / dt
and the observed command sat(v_EE, v_max), sat(w_EE, w_max), with sat(x, m) = x min(1, m / |x|)
(``max_twist_lin`` / ``max_twist_ang``; None observes the command unsaturated).
"""

from __future__ import annotations

from collections.abc import Callable

import torch

from ... import lie
from ...env_cfg import EeCommandCfg

# an evaluation trajectory: (env time [s] (N,), robot data) -> waypoint pos, quat, goal pos, quat (all in T)
ExternalTrajectory = Callable[[torch.Tensor, object], tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]]


def _uniform(shape, lo, hi, gen: torch.Generator, device) -> torch.Tensor:
    return lo + (hi - lo) * torch.rand(shape, generator=gen, device=device)


def sample_goal_positions(n: int, cfg: EeCommandCfg, shoulder_t: torch.Tensor, ground_z_t: float,
                          gen: torch.Generator, candidates: int = 32, ee_pos_t: torch.Tensor | None = None
                          ) -> torch.Tensor:
    """Goal positions (n, 3) in T by rejection sampling, ``candidates`` draws per env in one batch.

    Uniform in the ball: direction ~ normalised Gaussian, radius = R u^(1/3), about the shoulder. With
    ``max_goal_distance`` candidates farther than that from the EE (``ee_pos_t``) are rejected too. With
    ``near_goal_fraction`` p > 0 each env is "near" with probability p: its candidates are drawn uniformly in
    the ball of radius ``near_goal_distance`` about the EE instead, and the same rules reject them (outside the
    workspace ball, in the cuboid, below the ground, farther than ``max_goal_distance``). An env whose
    candidates are all rejected takes its EE position (no motion) or, without a distance limit and not near
    (probability ~1e-8 with the default cuboid), a point in front of the shoulder.
    """
    device = shoulder_t.device
    direction = lie.normalize(torch.randn(n, candidates, 3, generator=gen, device=device))
    u = torch.rand(n, candidates, 1, generator=gen, device=device) ** (1.0 / 3.0)
    points = shoulder_t + direction * (cfg.sphere_radius * u)
    near = torch.zeros(n, dtype=torch.bool, device=device)
    if cfg.near_goal_fraction > 0.0 and ee_pos_t is not None:  # draws nothing more when off (the paper's stream)
        near = torch.rand(n, generator=gen, device=device) < cfg.near_goal_fraction
        around_ee = ee_pos_t.unsqueeze(1) + direction * (cfg.near_goal_distance * u)
        points = torch.where(near.view(n, 1, 1), around_ee, points)
    lo, hi = torch.tensor(cfg.reject_box_min, device=device), torch.tensor(cfg.reject_box_max, device=device)
    in_box = ((points > lo) & (points < hi)).all(dim=-1)
    valid = ~in_box & (points[..., 2] > ground_z_t + cfg.min_goal_height)
    valid &= ~near.unsqueeze(1) | ((points - shoulder_t).norm(dim=-1) <= cfg.sphere_radius)  # a near point may leave it
    fallback = shoulder_t + torch.tensor([0.7 * cfg.sphere_radius, 0.0, 0.0], device=device)
    if near.any():  # a near env that finds no goal stays where its EE is
        fallback = torch.where(near.unsqueeze(-1), ee_pos_t, fallback)
    if cfg.max_goal_distance is not None and ee_pos_t is not None:
        valid &= (points - ee_pos_t.unsqueeze(1)).norm(dim=-1) <= cfg.max_goal_distance
        fallback = ee_pos_t
    first = torch.argmax(valid.int(), dim=1)  # index of the first valid candidate (0 if none)
    chosen = points[torch.arange(n, device=device), first]
    return torch.where(valid.any(dim=1, keepdim=True), chosen, fallback)


def reference_orientation(goal_pos_t: torch.Tensor) -> torch.Tensor:
    """Quaternion (n, 4) of the frame with z along the torso->goal vector and x along gravity (down).

    Where the goal lies (almost) straight above or below the torso, x falls back to the forward axis
    made orthogonal to z.
    """
    z = lie.normalize(goal_pos_t)  # the torso centre is the origin of T
    down = torch.tensor([0.0, 0.0, -1.0], device=goal_pos_t.device).expand_as(z)
    forward = torch.tensor([1.0, 0.0, 0.0], device=goal_pos_t.device).expand_as(z)
    x = down - (down * z).sum(-1, keepdim=True) * z
    x_fwd = forward - (forward * z).sum(-1, keepdim=True) * z
    x = torch.where(x.norm(dim=-1, keepdim=True) < 1e-3, x_fwd, x)
    x = lie.normalize(x)
    y = torch.cross(z, x, dim=-1)
    return lie.quat_from_matrix(torch.stack((x, y, z), dim=-1))  # columns are the frame's axes


def perturb_orientation(quat: torch.Tensor, max_angle: float, gen: torch.Generator) -> torch.Tensor:
    """q * Rx(a) * Ry(b) * Rz(c), each angle U(+-max_angle), about the frame's own axes."""
    n = quat.shape[0]
    angles = _uniform((n, 3), -max_angle, max_angle, gen, quat.device)
    eye = torch.eye(3, device=quat.device)
    for axis in range(3):
        quat = lie.quat_mul(quat, lie.quat_from_axis_angle(eye[axis].expand(n, 3), angles[:, axis]))
    return quat


def waypoint(start_pos, start_quat, goal_pos, goal_quat, alpha) -> tuple[torch.Tensor, torch.Tensor]:
    """Position lerp and orientation slerp at alpha (n,) in [0, 1]."""
    pos = start_pos + alpha.unsqueeze(-1) * (goal_pos - start_pos)
    return pos, lie.slerp(start_quat, goal_quat, alpha)


def saturate(x: torch.Tensor, limit: float | None) -> torch.Tensor:
    """x scaled down to norm ``limit`` where it is longer (direction kept); unchanged for None."""
    if limit is None:
        return x
    return x * (limit / x.norm(dim=-1, keepdim=True).clamp_min(limit))


def twist_command(wp_pos, wp_quat, ee_pos, ee_quat, dt: float, max_lin: float | None = None,
                  max_ang: float | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """(v, w) that move the EE pose onto the waypoint in one control step dt (saturated if limits given)."""
    return (saturate((wp_pos - ee_pos) / dt, max_lin),
            saturate(lie.boxminus(wp_quat, ee_quat) / dt, max_ang))


class EeTrajectoryCommand:
    """Per-env EE trajectories: sampling, timing, waypoints and the twist command."""

    def __init__(self, cfg: EeCommandCfg, num_envs: int, shoulder_t: torch.Tensor, ground_z_t: float,
                 dt: float, gen: torch.Generator):
        self.cfg, self.dt, self.gen = cfg, dt, gen
        self.shoulder_t, self.ground_z_t = shoulder_t, ground_z_t
        n, device = num_envs, shoulder_t.device
        unit = torch.tensor([1.0, 0.0, 0.0, 0.0], device=device)
        self.start_pos, self.goal_pos = torch.zeros(n, 3, device=device), torch.zeros(n, 3, device=device)
        self.start_quat, self.goal_quat = unit.repeat(n, 1), unit.repeat(n, 1)
        self.duration = torch.ones(n, device=device)  # [s]
        self.elapsed = torch.zeros(n, device=device)  # [s] since the trajectory started
        self.hold_left = torch.zeros(n, device=device)  # [s] left to hold the reached goal
        self.local = torch.zeros(n, dtype=torch.bool, device=device)
        self.time = torch.zeros(n, device=device)  # [s] since the env's reset (for external trajectories)
        self.waypoint_pos, self.waypoint_quat = torch.zeros(n, 3, device=device), unit.repeat(n, 1)
        self.lin_vel, self.ang_vel = torch.zeros(n, 3, device=device), torch.zeros(n, 3, device=device)
        self.external: ExternalTrajectory | None = None  # set by evaluation suites


    def set_cfg(self, cfg: EeCommandCfg) -> None:
        """New settings (a curriculum change): trajectories sampled from now on use them."""
        self.cfg = cfg
    def _new_trajectories(self, ids: torch.Tensor, ee_pos_t: torch.Tensor, ee_quat_t: torch.Tensor) -> None:
        """Start new trajectories for ``ids`` from the EE poses (n, 3), (n, 4)."""
        n, cfg, gen, device = len(ids), self.cfg, self.gen, self.shoulder_t.device
        goal_pos = sample_goal_positions(n, cfg, self.shoulder_t, self.ground_z_t, gen, ee_pos_t=ee_pos_t)
        goal_quat = perturb_orientation(reference_orientation(goal_pos), cfg.orientation_perturbation, gen)
        distance = (goal_pos - ee_pos_t).norm(dim=-1)
        angle = lie.quat_angle(goal_quat, ee_quat_t)
        duration = _uniform((n,), *cfg.duration_range, gen, device)
        duration = torch.maximum(duration, torch.maximum(distance / cfg.max_lin_speed, angle / cfg.max_ang_speed))
        self.start_pos[ids], self.start_quat[ids] = ee_pos_t, ee_quat_t
        self.goal_pos[ids], self.goal_quat[ids] = goal_pos, goal_quat
        self.duration[ids], self.elapsed[ids] = duration, 0.0
        self.hold_left[ids] = _uniform((n,), *cfg.hold_range, gen, device)
        self.local[ids] = torch.rand(n, generator=gen, device=device) < cfg.local_fraction

    def reset(self, ids: torch.Tensor, ee_pos_t: torch.Tensor, ee_quat_t: torch.Tensor) -> None:
        """New trajectories for reset envs, from their EE poses in T (full (N, ...) tensors)."""
        if len(ids):
            self.time[ids] = 0.0
            self._new_trajectories(ids, ee_pos_t[ids], ee_quat_t[ids])

    def step(self, advance: torch.Tensor, ee_pos_t: torch.Tensor, ee_quat_t: torch.Tensor, robot=None) -> None:
        """Advance the envs in ``advance`` (N,) by dt, resample finished holds, update waypoints and twist.

        With ``external`` set (evaluation), the waypoints come from it instead of the sampled trajectories.
        """
        dt = self.dt
        self.time += advance * dt
        self.elapsed += advance * dt
        reached = advance & (self.elapsed > self.duration)
        self.hold_left -= reached * dt
        finished = (reached & (self.hold_left <= 0)).nonzero().squeeze(-1)
        if len(finished):
            self._new_trajectories(finished, ee_pos_t[finished], ee_quat_t[finished])
        if self.external is not None:
            wp_pos, wp_quat, self.goal_pos, self.goal_quat = self.external(self.time + dt, robot)
        else:
            wp_pos, wp_quat = self._waypoints(ee_pos_t, ee_quat_t)
        self.waypoint_pos, self.waypoint_quat = wp_pos, wp_quat
        self.lin_vel, self.ang_vel = twist_command(wp_pos, wp_quat, ee_pos_t, ee_quat_t, dt)

    @property
    def observed_twist(self) -> tuple[torch.Tensor, torch.Tensor]:
        """The twist command as the policy observes it (saturated norms)."""
        return saturate(self.lin_vel, self.cfg.max_twist_lin), saturate(self.ang_vel, self.cfg.max_twist_ang)

    def _waypoints(self, ee_pos_t: torch.Tensor, ee_quat_t: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Waypoints of the next control step: global from T_s, local from the current EE pose."""
        dt = self.dt
        alpha_global = ((self.elapsed + dt) / self.duration).clamp(0.0, 1.0)
        alpha_local = (dt / (self.duration - self.elapsed).clamp_min(dt)).clamp(0.0, 1.0)
        alpha = torch.where(self.local, alpha_local, alpha_global)
        local = self.local.unsqueeze(-1)
        start_pos = torch.where(local, ee_pos_t, self.start_pos)
        start_quat = torch.where(local, ee_quat_t, self.start_quat)
        return waypoint(start_pos, start_quat, self.goal_pos, self.goal_quat, alpha)
