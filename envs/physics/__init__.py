"""Physics backends: one interface (``PhysicsBackend``) and its CPU MuJoCo implementation."""

from __future__ import annotations

import mujoco

from .backend import PhysicsBackend, PhysicsState, name_to_id
from .mujoco_cpu import MujocoCpuBackend, default_num_threads

BACKENDS = ("mujoco",)


def make_backend(
    name: str, model: mujoco.MjModel, num_envs: int, device: str = "cpu", nthread: int | None = None
) -> PhysicsBackend:
    """Create the backend ``name`` ("mujoco": CPU MuJoCo on native threads)."""
    if name == "mujoco":
        return MujocoCpuBackend(model, num_envs, nthread=nthread, device=device)
    raise ValueError(f"unknown physics backend '{name}'; valid: {BACKENDS}")


__all__ = ["BACKENDS", "MujocoCpuBackend", "PhysicsBackend", "PhysicsState", "default_num_threads",
           "make_backend", "name_to_id"]
