"""Evaluation paths of the EE in the task frame T (docs/design.md, "Evaluation protocol"), paper sec. 4.

A path is a dense polyline in T traversed at constant speed v: the desired position at time t is the
point at arc length s = v t. The orientation along it is the paper's "pointing outwards along torso -> EE
with x along gravity" (``reference_orientation``). numpy only: the evaluation suite (``envs.eval``) and
the torch-free deployment loop (``deploy.sim_loop``) share these paths.

    linear      30 cm along +x, +y or +z from a point in front of the shoulder
    circle      radius 0.2 m in the YZ plane 0.65 m in front of the robot, one turn
    semicircle  radius 0.6 m around the robot at shoulder height, from its right to its left
    sweep       semicircles over several radii and heights, alternating direction, joined by lines
    rotation    the EE held still while it turns +-45 deg about the x, y or z axis of T (a ``PosePath``)
    turning_line a line along y while the EE turns about x (a ``PosePath``)
A ``PosePath`` is a timed sequence of poses with its own orientations; ``load_path`` reads a user's from
YAML / CSV / npz. Both kinds answer ``pose(t, speed)`` and ``duration(speed)``. A ``PosePath`` in the world
frame (``frame="world"``) is fixed in the world: its frame is the task frame T where the robot stands when the
scored phase starts, and the EE is commanded to stay on it while the base moves (e.g. walks) underneath.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from . import se3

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

    def duration(self, speed: float) -> float:
        """[s] to traverse the path at ``speed`` [m/s]."""
        return self.length / speed

    def pose(self, t, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Positions (..., 3) and reference orientations (..., 4) at times t (...,) [s] at ``speed`` [m/s]."""
        pos = self.at(speed * np.asarray(t, dtype=np.float64))
        flat = pos.reshape(-1, 3)
        quat = np.stack([se3.reference_orientation(p) for p in flat]).reshape(*pos.shape[:-1], 4)
        return pos, quat

    def at(self, s) -> np.ndarray:
        """Positions (..., 3) at arc lengths s (...,), clamped to [0, length]."""
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.length)
        i = np.clip(np.searchsorted(self.cum, s, side="right"), 1, len(self.cum) - 1)
        s0, s1 = self.cum[i - 1], self.cum[i]
        w = ((s - s0) / np.maximum(s1 - s0, 1e-12))[..., None]
        return self.points[i - 1] + w * (self.points[i] - self.points[i - 1])


@dataclass
class PosePath:
    """A timed sequence of EE poses in the task frame T or the world frame (a user's motion, or a built-in
    orientation path): positions interpolated linearly and orientations by slerp between the samples, held
    after the last. ``speed`` is the playback rate (1: as timed)."""

    name: str
    times: np.ndarray  # (K,) [s], strictly rising, from 0
    points: np.ndarray  # (K, 3) [m] in ``frame``
    quats: np.ndarray  # (K, 4) (w, x, y, z), in ``frame``
    frame: str = "task"  # "task": T, moving with the robot; "world": T frozen where the scored phase starts

    def __post_init__(self) -> None:
        if self.frame not in FRAMES:
            raise ValueError(f"path '{self.name}': frame '{self.frame}' is not one of {', '.join(FRAMES)}")
        self.times = np.asarray(self.times, dtype=np.float64)
        self.points = np.asarray(self.points, dtype=np.float64).reshape(-1, 3)
        quats = np.asarray(self.quats, dtype=np.float64).reshape(-1, 4)
        for what, values in (("times", self.times), ("xyz", self.points), ("quaternions", quats)):
            if not np.isfinite(values).all():
                bad = int(np.flatnonzero(~np.isfinite(values.reshape(len(values), -1)).all(-1))[0])
                raise ValueError(f"path '{self.name}': {what} of sample {bad} is not finite")
        norms = np.linalg.norm(quats, axis=-1)
        if (norms < 1e-6).any():
            raise ValueError(f"path '{self.name}': the quaternion of sample {int(np.argmax(norms < 1e-6))} is zero "
                             "(no orientation); give (w, x, y, z) of unit length")
        self.quats = se3.normalize(quats)
        k = len(self.times)
        if k < 2 or self.points.shape[0] != k or self.quats.shape[0] != k:
            raise ValueError(f"path '{self.name}': need >= 2 samples with one time, xyz and quaternion each "
                             f"(got {k} times, {self.points.shape[0]} xyz, {self.quats.shape[0]} quaternions)")
        if abs(self.times[0]) > 1e-9 or np.any(np.diff(self.times) <= 0):
            raise ValueError(f"path '{self.name}': times must start at 0 and rise strictly")
        for i in range(1, k):  # the shorter way round between consecutive samples
            if np.dot(self.quats[i - 1], self.quats[i]) < 0:
                self.quats[i] = -self.quats[i]

    @classmethod
    def from_callable(cls, name: str, pose, duration: float, rate: float = 50.0, frame: str = "task") -> "PosePath":
        """Sample ``pose(t) -> (xyz (3,), quat (4,))`` every 1 / ``rate`` s over [0, duration] (a Python path)."""
        times = np.linspace(0.0, duration, max(2, int(round(duration * rate)) + 1))
        xyz, quat = zip(*(pose(float(t)) for t in times))
        return cls(name, times, np.array(xyz), np.array(quat), frame)

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=-1).sum())

    def duration(self, speed: float = 1.0) -> float:
        return float(self.times[-1]) / speed

    def pose(self, t, speed: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """Positions (..., 3) and orientations (..., 4) at times t (...,) [s] (clamped to the path's span)."""
        t = np.clip(np.asarray(t, dtype=np.float64) * speed, 0.0, self.times[-1])
        i = np.clip(np.searchsorted(self.times, t, side="right"), 1, len(self.times) - 1)
        t0, t1 = self.times[i - 1], self.times[i]
        w = (t - t0) / (t1 - t0)
        pos = self.points[i - 1] + w[..., None] * (self.points[i] - self.points[i - 1])
        q0, q1 = self.quats[i - 1], self.quats[i]
        return pos, se3.slerp(q0, q1, w)  # exp(w log(q1 q0^-1)) q0


FRAMES = ("task", "world")


def load_path(file: str) -> PosePath:
    """A timed EE path from YAML (``{name, frame, times, xyz, quat}``), CSV (columns t, x, y, z, qw, qx, qy, qz;
    a header line is skipped; a first line ``# frame: world`` sets the frame) or npz (arrays times, xyz, quat
    and optionally frame). Quaternions are (w, x, y, z); the frame is ``task`` (default) or ``world``. A file
    that cannot be read or decoded, or holds a bad path, is a ValueError that names it."""
    if not os.path.isfile(file):
        raise ValueError(f"{file}: no such path file")
    try:
        return _read_path(file)
    except ValueError as err:
        raise ValueError(str(err) if str(err).startswith(file) else f"{file}: {err}") from None
    except Exception as err:  # a decoder's own error (YAML, UTF-8, zip, numpy): the file is not a path file
        raise ValueError(f"{file}: cannot be read as a path file ({type(err).__name__}: {err})") from None


def _read_path(file: str) -> PosePath:
    ext = os.path.splitext(file)[1].lower()
    name = os.path.splitext(os.path.basename(file))[0]
    if ext in (".yaml", ".yml"):
        import yaml

        with open(file) as f:
            doc = yaml.safe_load(f) or {}
        if not isinstance(doc, dict):
            raise ValueError("a YAML path file is a mapping with times, xyz and quat (and optionally name, frame)")
        missing = [k for k in ("times", "xyz", "quat") if k not in doc]
        if missing:
            raise ValueError(f"{file}: missing {missing}; a path file has times, xyz and quat")
        return PosePath(str(doc.get("name", name)), doc["times"], doc["xyz"], doc["quat"], str(doc.get("frame", "task")))
    if ext == ".csv":
        rows = np.loadtxt(file, delimiter=",", skiprows=_header_lines(file), ndmin=2)
        if rows.shape[1] != 8:
            raise ValueError(f"{file}: a CSV path has 8 columns t, x, y, z, qw, qx, qy, qz; got {rows.shape[1]}")
        return PosePath(name, rows[:, 0], rows[:, 1:4], rows[:, 4:8], _csv_frame(file))
    if ext == ".npz":
        data = np.load(file)
        frame = str(data["frame"]) if "frame" in data else "task"
        return PosePath(name, data["times"], data["xyz"], data["quat"], frame)
    raise ValueError(f"{file}: unknown path format '{ext}'; use .yaml, .csv or .npz")


def _csv_lines(file: str) -> list[str]:
    with open(file) as f:
        return [f.readline() for _ in range(2)]


def _csv_frame(file: str) -> str:
    """The frame of a CSV path: ``# frame: <name>`` on its first line, else the task frame."""
    first = _csv_lines(file)[0].strip()
    if first.startswith("#") and first[1:].strip().startswith("frame:"):
        return first[1:].strip()[len("frame:"):].strip()
    return "task"


def _header_lines(file: str) -> int:
    """Lines before the numbers: an optional ``# frame:`` line, then an optional column header."""
    lines = _csv_lines(file)
    skip = 1 if lines[0].lstrip().startswith("#") else 0
    try:
        [float(x) for x in lines[skip].split(",")]
        return skip
    except ValueError:
        return skip + 1


ROTATION_POINT = (0.6, 0.0, 0.3)  # [m] in T: where the pure-rotation paths hold the EE
ROTATION_ANGLE = math.pi / 4  # [rad] +-45 deg
ROTATION_RATE = 0.5  # [rad/s]


def _about(axis: int, angle: float) -> np.ndarray:
    """The rotation by ``angle`` about axis 0 (x), 1 (y) or 2 (z): exp(angle e_axis)."""
    return se3.so3_exp(angle * np.eye(3)[axis])


def rotation(axis: int, point=ROTATION_POINT, angle: float = ROTATION_ANGLE, rate: float = ROTATION_RATE) -> PosePath:
    """The EE held at ``point`` while its orientation turns about task axis ``axis`` (0 x, 1 y, 2 z) from the
    reference orientation to +angle, to -angle and back, at ``rate``: zero linear velocity throughout."""
    p = np.array(point, dtype=np.float64)
    ref = se3.reference_orientation(p)
    knots = np.array([0.0, angle, -angle, 0.0])
    knot_t = np.concatenate(([0.0], np.cumsum(np.abs(np.diff(knots)) / rate)))
    times = np.linspace(0.0, knot_t[-1], int(knot_t[-1] * 50) + 1)
    theta = np.interp(times, knot_t, knots)
    quats = np.stack([se3.quat_mul(_about(axis, th), ref) for th in theta])  # about the axis of T: left product
    return PosePath(f"rotation_{'xyz'[axis]}", times, np.repeat(p[None], len(times), 0), quats)


def turning_line(length: float = 0.3, angle: float = math.pi / 6, speed: float = 0.05) -> PosePath:
    """A line along y of T at shoulder height while the EE turns about the x axis of T from -angle to +angle
    (relative to the reference orientation of the line's midpoint): an orientation that changes along the path."""
    start = np.array(LINEAR_START) + np.array([0.0, 0.0, 0.1])
    duration = length / speed
    times = np.linspace(0.0, duration, int(duration * 50) + 1)
    points = start + (times / duration)[:, None] * np.array([0.0, length, 0.0])
    ref = se3.reference_orientation(start + np.array([0.0, length / 2, 0.0]))
    quats = np.stack([se3.quat_mul(_about(0, th), ref) for th in np.linspace(-angle, angle, len(times))])
    return PosePath("turning_line", times, points, quats)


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
