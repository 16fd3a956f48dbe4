"""Physics backends: one interface (``PhysicsBackend``), CPU MuJoCo (default) and MuJoCo Warp (GPU)."""

from __future__ import annotations

import mujoco

from .backend import PhysicsBackend, PhysicsState, name_to_id
from .mujoco_cpu import MujocoCpuBackend, default_num_threads

BACKENDS = ("mujoco", "warp")


def make_backend(
    name: str, model: mujoco.MjModel, num_envs: int, device: str = "cpu", nthread: int | None = None
) -> PhysicsBackend:
    """Create the backend ``name`` ("mujoco": CPU MuJoCo on native threads; "warp": MuJoCo Warp on
    ``device``, a GPU, or Warp's CPU device for tests)."""
    if name == "mujoco":
        return MujocoCpuBackend(model, num_envs, nthread=nthread, device=device)
    if name == "warp":
        try:
            from .mujoco_warp import MujocoWarpBackend  # imported lazily: Warp is heavy and optional
        except ImportError as err:
            raise ImportError(f"the warp backend needs mujoco-warp: pip install -e '.[warp]' ({err})") from None
        return MujocoWarpBackend(model, num_envs, device=device)
    raise ValueError(f"unknown physics backend '{name}'; valid: {BACKENDS}")


__all__ = ["BACKENDS", "MujocoCpuBackend", "PhysicsBackend", "PhysicsState", "default_num_threads",
           "make_backend", "name_to_id"]
