"""Terrain (docs/design.md, "Terrain"): the ground of ``deploy.ground`` (a flat plane, or a grid of heightfield
tiles of increasing difficulty: the surface is defined there, in numpy, for the env and the deploy loop alike),
held in torch for the MDP. Every env is a separate MuJoCo world, so several envs may stand on one tile.
``height_at`` samples the same surface in torch (bilinear), for the terrain-relative heights the MDP reads
(torso height, foot heights, the task frame).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import mujoco
import torch

from deploy import ground as ground_np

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

    def as_ground(self) -> ground_np.Ground:
        heights = None if self.heights is None else self.heights.double().cpu().numpy()
        return ground_np.Ground(heights, self.origin, self.resolution, self.tile_centers.double().cpu().numpy())


def _from_ground(g: ground_np.Ground) -> Terrain:
    heights = None if g.heights is None else torch.tensor(g.heights, dtype=torch.float32)
    return Terrain(heights, g.origin, g.resolution, torch.tensor(g.tile_centers, dtype=torch.float32))


def flat_terrain() -> Terrain:
    return _from_ground(ground_np.flat())


def rough_terrain(cfg: TerrainCfg, seed: int) -> Terrain:
    """The tiled heightfield of ``cfg`` (rows = levels along x, columns = tiles along y): ``deploy.ground.rough``."""
    return _from_ground(ground_np.rough(seed, **{k: asdict(cfg)[k] for k in ground_np.ROUGH_KEYS}))


def make_terrain(cfg: TerrainCfg, seed: int) -> Terrain:
    return flat_terrain() if cfg.type == "plane" else rough_terrain(cfg, seed)


def add_to_spec(spec: mujoco.MjSpec, terrain: Terrain, floor_geom: str = "floor") -> None:
    """Turn the model's floor plane into the terrain heightfield (the plane stays for flat terrain)."""
    ground_np.add_to_spec(spec, terrain.as_ground(), floor_geom)
