"""CPU MuJoCo backend: ``mujoco.batch.Batch`` steps all envs on native threads.

Each env is one row of the batch's integration state (qpos, qvel, warm start, ctrl, xfrc_applied, ...).
One ``step`` is one call into MuJoCo for all envs and all substeps, with the GIL released; MuJoCo
guarantees results bit-identical to a serial loop at any thread count. Per-env model parameters
(friction, masses) are the batch's expanded model fields. After the call, the bound outputs are copied
once into preallocated float32 torch tensors (``state``); there is no per-env Python work.
"""

from __future__ import annotations

import os

import mujoco
import numpy as np
import torch
from mujoco import batch as mjbatch

from .backend import PhysicsBackend, PhysicsState


def default_num_threads() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _ids(env_ids: torch.Tensor | np.ndarray) -> np.ndarray:
    """Env ids as int32 numpy; they must be sorted and unique (the batch API's contract)."""
    ids = env_ids.detach().cpu().numpy() if isinstance(env_ids, torch.Tensor) else np.asarray(env_ids)
    ids = ids.astype(np.int32).reshape(-1)
    if ids.size > 1 and not (np.diff(ids) > 0).all():
        raise ValueError("env_ids must be sorted and unique (e.g. from torch.nonzero)")
    return ids


def _np(x: torch.Tensor) -> np.ndarray:
    return x.detach().cpu().numpy()


class MujocoCpuBackend(PhysicsBackend):
    """``num_envs`` simulations of ``model`` on ``nthread`` threads (default: all CPUs of this process)."""

    def __init__(self, model: mujoco.MjModel, num_envs: int, nthread: int | None = None, device: str = "cpu"):
        self.model = model
        self.num_envs = int(num_envs)
        self.nthread = default_num_threads() if nthread is None else int(nthread)
        self.device = torch.device(device)
        self._batch = mjbatch.Batch(model, self.num_envs, nthread=self.nthread, persistent=False)
        b = self._batch
        # live views of the state rows (writes are the next call's state)
        self._qpos, self._qvel, self._ctrl = b.bind("qpos"), b.bind("qvel"), b.bind("ctrl")
        self._warmstart, self._xfrc = b.bind("qacc_warmstart"), b.bind("xfrc_applied")
        # outputs refreshed after every call
        self._site_xpos, self._site_xmat = b.bind("site_xpos"), b.bind("site_xmat")
        self._sensordata, self._actuator_force = b.bind("sensordata"), b.bind("actuator_force")
        self._nominal_mass = model.body_mass.copy()
        self._nominal_inertia = model.body_inertia.copy()
        self.state = self._allocate_state()
        self._vel_stage = int(mujoco.mjtStage.mjSTAGE_VEL)
        # every env starts at the model's default state (qpos0) with derived quantities computed
        b.reset()
        self._refresh()

    def _allocate_state(self) -> PhysicsState:
        m, n = self.model, self.num_envs
        # host tensors whose numpy views receive the copies; mirrored to the device if it is not the CPU
        self._host = PhysicsState(
            qpos=torch.zeros(n, m.nq),
            qvel=torch.zeros(n, m.nv),
            site_pos=torch.zeros(n, m.nsite, 3),
            site_rot=torch.zeros(n, m.nsite, 3, 3),
            sensordata=torch.zeros(n, m.nsensordata),
            actuator_force=torch.zeros(n, m.nu),
        )
        if self.device.type == "cpu":
            return self._host
        return PhysicsState(**{k: v.to(self.device) for k, v in vars(self._host).items()})

    def _refresh(self) -> None:
        """Copy the batch's state and outputs into the torch state (one copy each, float64 -> float32)."""
        h = self._host
        np.copyto(h.qpos.numpy(), self._qpos)
        np.copyto(h.qvel.numpy(), self._qvel)
        np.copyto(h.site_pos.numpy(), self._site_xpos)
        np.copyto(h.site_rot.numpy().reshape(self.num_envs, -1, 9), self._site_xmat)
        np.copyto(h.sensordata.numpy(), self._sensordata)
        np.copyto(h.actuator_force.numpy(), self._actuator_force)
        if self.state is not h:
            for name, dst in vars(self.state).items():
                dst.copy_(getattr(h, name), non_blocking=True)

    def step(self, targets: torch.Tensor, nsubsteps: int) -> torch.Tensor:
        np.copyto(self._ctrl, _np(targets))
        warnings_before = self._batch.warning[:, :, 1].copy()
        diverged = np.zeros(self.num_envs, dtype=bool)
        try:
            self._batch.step(nstep=int(nsubsteps), stage=self._vel_stage)
        except mjbatch.SimulationError as err:  # those envs kept their previous state
            diverged[err.ids] = True
        diverged |= (self._batch.warning[:, :, 1] > warnings_before).any(axis=1)
        diverged |= ~np.isfinite(self._qpos).all(axis=1) | ~np.isfinite(self._qvel).all(axis=1)
        self._refresh()
        return torch.from_numpy(diverged).to(self.device)

    def reset(self, env_ids: torch.Tensor, qpos: torch.Tensor, qvel: torch.Tensor) -> None:
        ids = _ids(env_ids)
        if len(ids) == 0:
            return
        qpos_np, qvel_np = _np(qpos), _np(qvel)
        self._qpos[ids] = qpos_np
        self._qvel[ids] = qvel_np
        self._ctrl[ids] = qpos_np[:, self.model.nq - self.model.nu :]
        self._warmstart[ids] = 0.0
        self._batch.forward(ids)  # derived quantities and sensors of the new state
        self._refresh()

    def add_qvel(self, env_ids: torch.Tensor, delta: torch.Tensor) -> None:
        ids = _ids(env_ids)
        self._qvel[ids] += _np(delta)

    def set_external_wrench(self, body_ids: torch.Tensor, wrench: torch.Tensor) -> None:
        self._xfrc[:, _np(body_ids).astype(np.int64)] = _np(wrench)

    def set_geom_friction(self, env_ids: torch.Tensor, geom_ids: torch.Tensor, friction: torch.Tensor) -> None:
        ids = _ids(env_ids)
        table = self._batch.expand("geom_friction")
        table[ids[:, None], _np(geom_ids).astype(np.int64)[None, :], 0] = _np(friction)

    def set_body_mass(self, env_ids: torch.Tensor, body_id: int, mass: torch.Tensor) -> None:
        ids = _ids(env_ids)
        mass_np = _np(mass).astype(np.float64)
        self._batch.expand("body_mass")[ids, body_id] = mass_np
        nominal = self._nominal_mass[body_id]
        scale = mass_np / nominal if nominal > 0 else np.zeros_like(mass_np)
        self._batch.expand("body_inertia")[ids, body_id] = self._nominal_inertia[body_id] * scale[:, None]
        self._batch.set_const(ids)

    # --- helpers for tools that need one env as plain MuJoCo objects (rendering, viewers, tests) ---
    def get_data(self, env_id: int) -> mujoco.MjData:
        """MjData of one env (its state, with kinematics recomputed) on its per-env model."""
        model = self._batch.get_model(env_id)
        data = self._batch.get_data(env_id)
        mujoco.mj_forward(model, data)
        return data

    def get_model(self, env_id: int) -> mujoco.MjModel:
        """MjModel of one env, with its randomized parameters."""
        return self._batch.get_model(env_id)
