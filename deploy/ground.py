"""The ground, in numpy (docs/design.md, "Terrain"): a flat plane, or a grid of heightfield tiles of increasing
difficulty. The training env (``envs.mdp.terrain``, in torch) and the deploy loop (``deploy.sim_loop``) build the
same surface from the same settings and seed.

Rough ground is one MuJoCo heightfield covering ``num_levels`` rows x ``num_tiles`` columns of square tiles.
Level l has difficulty d = l / (num_levels - 1) (with ``fixed_level`` k every row has k's difficulty):
    h(x, y) = hill(x, y) + bumps(x, y)
    hill   = +-A (1 + cos(pi r / R)) / 2 for r < R (R = half a tile), with A = 2 R tan(d max_slope) / pi so
             that the steepest slope is d * max_slope; zero at the tile border, so tiles join without steps
    bumps  = U(-b/2, b/2) per cell with b = d * max_bump_height, smoothed by a 3x3 box filter
Level 0 is flat. ``height_at`` samples the surface bilinearly between grid points, as MuJoCo's heightfield does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

SPAWN_CLEARANCE = 0.03  # [m] extra drop height on rough ground
SPAWN_XY_JITTER = 1.0  # [m] U(+-) around a tile's centre (the env's)
ROUGH_KEYS = ("num_levels", "num_tiles", "tile_size", "resolution", "max_bump_height", "max_slope", "fixed_level")


@dataclass
class Ground:
    """Heights on a regular grid (None for the flat plane) and the spawn point of every tile."""

    heights: np.ndarray | None  # (ny, nx) [m], grid point (j, i) at (x0 + i res, y0 + j res)
    origin: tuple[float, float]  # (x0, y0) [m] world position of grid point (0, 0)
    resolution: float  # [m]
    tile_centers: np.ndarray  # (num_levels, num_tiles, 3) world spawn points (x, y, ground z)

    def height_at(self, xy: np.ndarray) -> np.ndarray:
        """Ground height [m] below world points xy (..., 2); 0 on the plane; clamped at the border."""
        xy = np.asarray(xy, dtype=np.float64)
        if self.heights is None:
            return np.zeros(xy.shape[:-1])
        ny, nx = self.heights.shape
        gx = np.clip((xy[..., 0] - self.origin[0]) / self.resolution, 0, nx - 1.001)
        gy = np.clip((xy[..., 1] - self.origin[1]) / self.resolution, 0, ny - 1.001)
        i0, j0 = np.floor(gx).astype(int), np.floor(gy).astype(int)
        fx, fy = gx - i0, gy - j0
        h = self.heights
        return ((h[j0, i0] * (1 - fx) + h[j0, i0 + 1] * fx) * (1 - fy)
                + (h[j0 + 1, i0] * (1 - fx) + h[j0 + 1, i0 + 1] * fx) * fy)


def flat() -> Ground:
    return Ground(None, (0.0, 0.0), 1.0, np.zeros((1, 1, 3)))


def _tile_heights(n: int, res: float, difficulty: float, tile_size: float, max_slope: float, max_bump: float,
                  rng: np.random.Generator) -> np.ndarray:
    """Heights (n, n) of one tile at ``difficulty`` in [0, 1]."""
    coords = (np.arange(n) - (n - 1) / 2) * res
    x, y = np.meshgrid(coords, coords)
    radius = 0.5 * tile_size
    r = np.hypot(x, y)
    amplitude = 2 * radius * math.tan(difficulty * max_slope) / math.pi * rng.choice([-1.0, 1.0])
    hill = np.where(r < radius, 0.5 * amplitude * (1 + np.cos(np.pi * np.minimum(r / radius, 1.0))), 0.0)
    bump = difficulty * max_bump
    noise = rng.uniform(-0.5 * bump, 0.5 * bump, size=(n + 2, n + 2))
    smooth = sum(noise[dj : dj + n, di : di + n] for dj in range(3) for di in range(3)) / 9.0
    return hill + smooth


def rough(seed: int, num_levels: int, num_tiles: int, tile_size: float, resolution: float, max_bump_height: float,
          max_slope: float, fixed_level: int | None = None) -> Ground:
    """The tiled heightfield (rows = levels along x, columns = tiles along y) of these settings (``ROUGH_KEYS``
    of ``env.terrain``) and ``seed``."""
    rng = np.random.default_rng(seed)
    n = int(round(tile_size / resolution))  # cells per tile side
    heights = np.zeros((num_tiles * n + 1, num_levels * n + 1))  # rows along y, columns along x
    centers = np.zeros((num_levels, num_tiles, 3))
    for lvl in range(num_levels):
        difficulty = (lvl if fixed_level is None else fixed_level) / max(num_levels - 1, 1)
        for col in range(num_tiles):
            tile = _tile_heights(n + 1, resolution, difficulty, tile_size, max_slope, max_bump_height, rng)
            heights[col * n : (col + 1) * n + 1, lvl * n : (lvl + 1) * n + 1] = tile
            centers[lvl, col, :2] = ((lvl + 0.5) * tile_size, (col + 0.5) * tile_size)
    heights = heights.astype(np.float32).astype(np.float64)  # the env's float32 grid, for the same surface
    ground = Ground(heights, (0.0, 0.0), resolution, centers)
    ground.tile_centers[..., 2] = ground.height_at(centers[..., :2])
    return ground


def from_settings(terrain: dict, seed: int) -> Ground:
    """The ground of an ``env.terrain`` config as plain data (a deployment card's) and the env's seed."""
    if terrain.get("type", "rough") == "plane":
        return flat()
    return rough(seed, **{k: terrain[k] for k in ROUGH_KEYS if k in terrain})


def add_to_spec(spec: mujoco.MjSpec, ground: Ground, floor_geom: str = "floor") -> None:
    """Turn the model's floor plane into the ground's heightfield (the plane stays for flat ground).

    MuJoCo heightfield data is row-major with rows along +y from -size_y and columns along +x, normalised
    to [0, 1] of the elevation range, which matches ``Ground.heights[j, i]``.
    """
    if ground.heights is None:
        return
    h = np.asarray(ground.heights, dtype=np.float64)
    ny, nx = h.shape
    lo, hi = float(h.min()), float(h.max())
    elevation = max(hi - lo, 1e-3)
    half_x, half_y = 0.5 * (nx - 1) * ground.resolution, 0.5 * (ny - 1) * ground.resolution
    hfield = spec.add_hfield()
    hfield.name, hfield.nrow, hfield.ncol = "terrain", ny, nx
    hfield.size = [half_x, half_y, elevation, 1.0]  # (radius x, radius y, elevation, depth below)
    hfield.userdata = ((h - lo) / elevation).reshape(-1).tolist()
    floor = spec.geom(floor_geom)
    floor.type, floor.hfieldname, floor.material = mujoco.mjtGeom.mjGEOM_HFIELD, "terrain", ""
    floor.pos = [ground.origin[0] + half_x, ground.origin[1] + half_y, lo]
