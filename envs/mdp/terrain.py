"""Terrain (docs/design.md, "Terrain"): a flat plane, or a grid of heightfield tiles of increasing difficulty.

Rough terrain is one MuJoCo heightfield covering ``num_levels`` rows x ``num_tiles`` columns of square
tiles. Level l has difficulty d = l / (num_levels - 1):
    h(x, y) = hill(x, y) + bumps(x, y)
    hill   = +-A (1 + cos(pi r / R)) / 2 for r < R (R = half a tile), with A = 2 R tan(d max_slope) / pi so
             that the steepest slope is d * max_slope; zero at the tile border, so tiles join without steps
    bumps  = U(-b/2, b/2) per cell with b = d * max_bump_height, smoothed by a 3x3 box filter
Level 0 is flat. With ``fixed_level`` every row has that level's difficulty (an evaluation ground). Every env is a separate MuJoCo world, so several envs may stand on one tile.
``height_at`` samples the same surface in torch (bilinear), for the terrain-relative heights the MDP
reads (torso height, foot heights, the task frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
import torch

from ..env_cfg import TerrainCfg


@dataclass
class Terrain:
    """Heights on a regular grid (None for the flat plane) and the spawn point of every tile."""

    heights: torch.Tensor | None  # (ny, nx) [m], grid point (j, i) at (x0 + i res, y0 + j res)
    origin: tuple[float, float]  # (x0, y0) [m] world position of grid point (0, 0)
    resolution: float  # [m]
    tile_centers: torch.Tensor  # (num_levels, num_tiles, 3) world spawn points (x, y, ground z)

    @property
    def num_levels(self) -> int:
        return self.tile_centers.shape[0]

    def to(self, device: torch.device) -> "Terrain":
        heights = None if self.heights is None else self.heights.to(device)
        return Terrain(heights, self.origin, self.resolution, self.tile_centers.to(device))

    def height_at(self, xy: torch.Tensor) -> torch.Tensor:
        """Ground height [m] below world points xy (..., 2); 0 on the plane; clamped at the border."""
        if self.heights is None:
            return torch.zeros(xy.shape[:-1], dtype=xy.dtype, device=xy.device)
        ny, nx = self.heights.shape
        gx = ((xy[..., 0] - self.origin[0]) / self.resolution).clamp(0, nx - 1.001)
        gy = ((xy[..., 1] - self.origin[1]) / self.resolution).clamp(0, ny - 1.001)
        i0, j0 = gx.floor().long(), gy.floor().long()
        fx, fy = gx - i0, gy - j0
        h = self.heights
        h00, h01 = h[j0, i0], h[j0, i0 + 1]
        h10, h11 = h[j0 + 1, i0], h[j0 + 1, i0 + 1]
        return (h00 * (1 - fx) + h01 * fx) * (1 - fy) + (h10 * (1 - fx) + h11 * fx) * fy


def flat_terrain() -> Terrain:
    return Terrain(None, (0.0, 0.0), 1.0, torch.zeros(1, 1, 3))


def _tile_heights(n: int, res: float, difficulty: float, cfg: TerrainCfg, rng: np.random.Generator) -> np.ndarray:
    """Heights (n, n) of one tile at ``difficulty`` in [0, 1]."""
    coords = (np.arange(n) - (n - 1) / 2) * res
    x, y = np.meshgrid(coords, coords)
    radius = 0.5 * cfg.tile_size
    r = np.hypot(x, y)
    amplitude = 2 * radius * math.tan(difficulty * cfg.max_slope) / math.pi * rng.choice([-1.0, 1.0])
    hill = np.where(r < radius, 0.5 * amplitude * (1 + np.cos(np.pi * np.minimum(r / radius, 1.0))), 0.0)
    bump = difficulty * cfg.max_bump_height
    noise = rng.uniform(-0.5 * bump, 0.5 * bump, size=(n + 2, n + 2))
    smooth = sum(noise[dj : dj + n, di : di + n] for dj in range(3) for di in range(3)) / 9.0
    return hill + smooth


def rough_terrain(cfg: TerrainCfg, seed: int) -> Terrain:
    """The tiled heightfield of ``cfg`` (rows = levels along x, columns = tiles along y)."""
    rng = np.random.default_rng(seed)
    n = int(round(cfg.tile_size / cfg.resolution))  # cells per tile side
    levels, tiles = cfg.num_levels, cfg.num_tiles
    heights = np.zeros((tiles * n + 1, levels * n + 1))  # rows along y, columns along x
    centers = np.zeros((levels, tiles, 3))
    for lvl in range(levels):
        difficulty = (lvl if cfg.fixed_level is None else cfg.fixed_level) / max(levels - 1, 1)
        for col in range(tiles):
            tile = _tile_heights(n + 1, cfg.resolution, difficulty, cfg, rng)
            heights[col * n : (col + 1) * n + 1, lvl * n : (lvl + 1) * n + 1] = tile
            centers[lvl, col, :2] = ((lvl + 0.5) * cfg.tile_size, (col + 0.5) * cfg.tile_size)
    heights_t = torch.tensor(heights, dtype=torch.float32)
    terrain = Terrain(heights_t, (0.0, 0.0), cfg.resolution, torch.tensor(centers, dtype=torch.float32))
    terrain.tile_centers[..., 2] = terrain.height_at(terrain.tile_centers[..., :2])
    return terrain


def make_terrain(cfg: TerrainCfg, seed: int) -> Terrain:
    return flat_terrain() if cfg.type == "plane" else rough_terrain(cfg, seed)


def add_to_spec(spec: mujoco.MjSpec, terrain: Terrain, floor_geom: str = "floor") -> None:
    """Turn the model's floor plane into the terrain heightfield (the plane stays for flat terrain).

    MuJoCo heightfield data is row-major with rows along +y from -size_y and columns along +x, normalised
    to [0, 1] of the elevation range, which matches ``Terrain.heights[j, i]``.
    """
    if terrain.heights is None:
        return
    h = terrain.heights.double().numpy()
    ny, nx = h.shape
    lo, hi = float(h.min()), float(h.max())
    elevation = max(hi - lo, 1e-3)
    half_x, half_y = 0.5 * (nx - 1) * terrain.resolution, 0.5 * (ny - 1) * terrain.resolution
    hfield = spec.add_hfield()
    hfield.name, hfield.nrow, hfield.ncol = "terrain", ny, nx
    hfield.size = [half_x, half_y, elevation, 1.0]  # (radius x, radius y, elevation, depth below)
    hfield.userdata = ((h - lo) / elevation).reshape(-1).tolist()
    floor = spec.geom(floor_geom)
    floor.type, floor.hfieldname, floor.material = mujoco.mjtGeom.mjGEOM_HFIELD, "terrain", ""
    floor.pos = [terrain.origin[0] + half_x, terrain.origin[1] + half_y, lo]
