"""The physics backend interface (docs/design.md, "Physics backends").

A backend steps ``num_envs`` copies of one MuJoCo model and exposes their state as batched torch tensors.
It knows nothing of the MDP: the environment reads named slices of these arrays (``envs.scene``).

Conventions of the exposed state (MuJoCo's):
  * ``qpos``: free joint (x, y, z, qw, qx, qy, qz) then hinge angles;
  * ``qvel``: free joint linear velocity in the WORLD frame, angular velocity in the BODY frame, then
    hinge rates;
  * ``site_pos`` / ``site_rot``: world-frame site positions (N, nsite, 3) and rotation matrices
    (N, nsite, 3, 3), computed at the new state after a step;
  * ``sensordata``: the model's sensors (N, nsensordata); position/velocity sensors describe the new state,
    contact-force sensors the last substep (forces are acceleration-stage quantities);
  * ``actuator_force``: the actuator forces [N m] applied during the last substep (N, nu).
"""

from __future__ import annotations

import difflib
from abc import ABC, abstractmethod
from dataclasses import dataclass

import mujoco
import torch


@dataclass
class PhysicsState:
    """Batched simulator state, refreshed in place after every step and reset (float32 tensors)."""

    qpos: torch.Tensor
    qvel: torch.Tensor
    site_pos: torch.Tensor
    site_rot: torch.Tensor
    sensordata: torch.Tensor
    actuator_force: torch.Tensor

    def rows(self, ids: torch.Tensor) -> "PhysicsState":
        """The state of envs ``ids`` only (copies)."""
        return PhysicsState(**{k: v[ids] for k, v in vars(self).items()})


class PhysicsBackend(ABC):
    """N simulations of one model: step with held targets, reset subsets, per-env parameters and wrenches."""

    model: mujoco.MjModel
    """The host model (names, sizes, nominal parameters)."""
    num_envs: int
    device: torch.device
    state: PhysicsState

    @property
    def substep_dt(self) -> float:
        """Physics time step [s]."""
        return float(self.model.opt.timestep)

    @abstractmethod
    def step(self, targets: torch.Tensor, nsubsteps: int) -> torch.Tensor:
        """Hold the actuator targets (N, nu) for ``nsubsteps`` physics steps, then refresh ``state``.

        Returns a bool tensor (N,): envs whose simulation diverged during the call (NaN/inf state, MuJoCo
        warnings such as bad qacc, or a MuJoCo error). Those envs hold an unusable state until reset.
        """

    @abstractmethod
    def reset(self, env_ids: torch.Tensor, qpos: torch.Tensor, qvel: torch.Tensor) -> None:
        """Set the state of ``env_ids`` (n,), sorted and unique, to ``qpos`` (n, nq), ``qvel`` (n, nv), actuator targets to the
        joint positions, clear warm starts, and recompute their derived state. Other envs are untouched."""

    @abstractmethod
    def add_qvel(self, env_ids: torch.Tensor, delta: torch.Tensor) -> None:
        """Add ``delta`` (n, nv) to the velocities of ``env_ids`` (velocity pushes), at the next step."""

    @abstractmethod
    def set_external_wrench(self, body_ids: torch.Tensor, wrench: torch.Tensor) -> None:
        """Apply world-frame wrenches (N, nb, 6) = (force, torque) at the COMs of ``body_ids`` (nb,), held
        until changed."""

    @abstractmethod
    def set_geom_friction(self, env_ids: torch.Tensor, geom_ids: torch.Tensor, friction: torch.Tensor) -> None:
        """Set the sliding friction coefficient (n, ng) of ``geom_ids`` (ng,) for ``env_ids`` (n,)."""

    @abstractmethod
    def set_body_mass(self, env_ids: torch.Tensor, body_id: int, mass: torch.Tensor) -> None:
        """Set the mass [kg] (n,) of one body for ``env_ids``; its rotational inertia is scaled with the mass
        (a body of nominal mass 0 is a point mass at its frame) and the model constants are recomputed."""

    def name_to_id(self, obj: mujoco.mjtObj, name: str) -> int:
        """Id of a named model object; an error naming the closest valid names if there is none."""
        return name_to_id(self.model, obj, name)


def name_to_id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    """Id of a named model object; an error naming the closest valid names if there is none."""
    idx = mujoco.mj_name2id(model, obj, name)
    if idx < 0:
        kind = obj.name[6:].lower()  # mjOBJ_SITE -> site
        count = {"body": model.nbody, "geom": model.ngeom, "site": model.nsite, "sensor": model.nsensor,
                 "joint": model.njnt, "actuator": model.nu}[kind]
        names = [mujoco.mj_id2name(model, obj, i) or "" for i in range(count)]
        close = difflib.get_close_matches(name, names, n=3)
        raise KeyError(f"the model has no {kind} named '{name}'; closest: {close}")
    return idx
