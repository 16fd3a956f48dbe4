"""Evaluation paths of the EE in the task frame T (SPEC 7, paper sec. 4).

A path is a dense polyline in T traversed at constant speed v: the desired position at time t is the
point at arc length s = v t. The orientation along it is the paper's "pointing outwards along torso -> EE
with x along gravity" (``reference_orientation``). numpy only: the evaluation suite (``envs.eval``) and
the torch-free deployment loop (``deploy.sim_loop``) share these paths.

    linear      30 cm along +x, +y or +z from a point in front of the shoulder
    circle      radius 0.2 m in the YZ plane 0.65 m in front of the robot, one turn
    semicircle  radius 0.6 m around the robot at shoulder height, from its right to its left
    sweep       semicircles over several radii and heights, alternating direction, joined by lines
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

APPROACH_S = 6.0  # [s] every evaluation run first moves the EE from its pose after the reset to the path start
#                  (about 0.8 m from the reset pose: ~0.13 m/s, inside the training commands)
SETTLE_S = 1.0  # [s] and holds it there before the scored phase
# points in T [m]: the T origin is at the torso's x, y and nominal height
LINEAR_START = (0.55, -0.15, 0.25)
CIRCLE_CENTER = (0.65, 0.0, 0.35)
CIRCLE_RADIUS = 0.2
SEMICIRCLE_RADIUS = 0.6
SEMICIRCLE_HEIGHT = 0.3
SWEEP_RADII = (0.5, 0.7)
SWEEP_HEIGHTS = (0.15, 0.45)
SAMPLES_PER_M = 2000  # polyline density (0.5 mm)


@dataclass
class Path:
    name: str
    points: np.ndarray  # (K, 3) polyline in T
    cum: np.ndarray = field(init=False)  # (K,) arc length at each point

    def __post_init__(self) -> None:
        seg = np.linalg.norm(self.points[1:] - self.points[:-1], axis=-1)
        self.cum = np.concatenate((np.zeros(1), np.cumsum(seg)))

    @property
    def length(self) -> float:
        return float(self.cum[-1])

    def at(self, s) -> np.ndarray:
        """Positions (..., 3) at arc lengths s (...,), clamped to [0, length]."""
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.length)
        i = np.clip(np.searchsorted(self.cum, s, side="right"), 1, len(self.cum) - 1)
        s0, s1 = self.cum[i - 1], self.cum[i]
        w = ((s - s0) / np.maximum(s1 - s0, 1e-12))[..., None]
        return self.points[i - 1] + w * (self.points[i] - self.points[i - 1])


def _n(length: float) -> int:
    return max(int(length * SAMPLES_PER_M), 2)


def linear(axis: int, length: float = 0.3) -> Path:
    """``length`` m along axis 0 (x), 1 (y) or 2 (z) of T."""
    t = np.linspace(0.0, length, _n(length))[:, None]
    direction = np.zeros(3)
    direction[axis] = 1.0
    return Path(f"linear_{'xyz'[axis]}", np.array(LINEAR_START) + t * direction)


def circle(radius: float = CIRCLE_RADIUS, center=CIRCLE_CENTER) -> Path:
    """One turn in the YZ plane, starting at the bottom."""
    phi = np.linspace(0.0, 2 * math.pi, _n(2 * math.pi * radius))
    c = np.array(center)
    pts = np.stack((np.full_like(phi, c[0]), c[1] + radius * np.sin(phi), c[2] - radius * np.cos(phi)), -1)
    return Path("circle", pts)


def _arc(radius: float, height: float, reverse: bool = False) -> np.ndarray:
    phi = np.linspace(-math.pi / 2, math.pi / 2, _n(math.pi * radius))
    if reverse:
        phi = phi[::-1]
    return np.stack((radius * np.cos(phi), radius * np.sin(phi), np.full_like(phi, height)), -1)


def semicircle(radius: float = SEMICIRCLE_RADIUS, height: float = SEMICIRCLE_HEIGHT) -> Path:
    """Half a circle around the torso's vertical axis, from the robot's right (-y) to its left (+y)."""
    return Path("semicircle", _arc(radius, height))


def workspace_sweep(radii=SWEEP_RADII, heights=SWEEP_HEIGHTS) -> Path:
    """Semicircles of every radius at every height; consecutive arcs alternate direction and are joined
    by straight lines (the concatenated polyline)."""
    arcs = [_arc(r, h, reverse=k % 2 == 1) for k, (h, r) in enumerate((h, r) for h in heights for r in radii)]
    return Path("workspace_sweep", np.concatenate(arcs))
