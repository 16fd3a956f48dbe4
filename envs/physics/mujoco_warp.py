"""MuJoCo Warp backend: all envs as the worlds of one ``mujoco_warp`` model/data on a GPU
(or, slowly, on Warp's CPU device for tests).

The state tensors of ``state`` ARE the Warp arrays (``wp.to_torch``, no copies): the MDP reads them in
place on the device. Per-env model fields (foot friction, masses and inertias, and the constants
``set_const`` derives from them) are batched Warp model fields. After the substeps, position and velocity
stages and their sensors are recomputed at the new state (as the CPU backend's ``mjSTAGE_VEL``); contact
forces are the last substep's. float32 throughout (MuJoCo Warp's precision).
Kernels are compiled on first use (about a minute on the CPU device) and cached by Warp on disk
(``WARP_CACHE_PATH``, default ~/.cache/warp).
"""

from __future__ import annotations

import copy
import dataclasses

import mujoco
import torch

from .backend import PhysicsBackend, PhysicsState

# model fields made per-world (when MuJoCo Warp allows batching them): what randomization writes and what
# set_const derives from it
BATCHED_FIELDS = ("geom_friction", "body_mass", "body_inertia", "body_subtreemass", "body_invweight0",
                  "dof_invweight0", "actuator_acc0")


def _ids(env_ids) -> torch.Tensor:
    return torch.as_tensor(env_ids).long().reshape(-1)


class MujocoWarpBackend(PhysicsBackend):
    def __init__(self, model: mujoco.MjModel, num_envs: int, device: str = "cuda:0", nconmax: int = 48,
                 njmax: int = 160):
        import mujoco_warp as mjw
        import warp as wp

        self._wp, self._mjw = wp, mjw
        wp.init()
        self.model, self.num_envs = model, int(num_envs)
        self.device = torch.device(device)
        self.wp_device = "cpu" if self.device.type == "cpu" else f"cuda:{self.device.index or 0}"
        fields = {f.name: f.type for f in dataclasses.fields(mjw.Model)}
        batch = {name: self.num_envs for name in BATCHED_FIELDS
                 if name in fields and getattr(fields[name], "shape", ("",))[0] == "*"}
        with wp.ScopedDevice(self.wp_device):
            self.m = mjw.put_model(model, batch_sizes=batch)
            data = mujoco.MjData(model)
            mujoco.mj_forward(model, data)
            self.d = mjw.put_data(model, data, nworld=self.num_envs, nconmax=nconmax, njmax=njmax)
        t = wp.to_torch
        d = self.d
        self.state = PhysicsState(qpos=t(d.qpos), qvel=t(d.qvel), site_pos=t(d.site_xpos), site_rot=t(d.site_xmat),
                                  sensordata=t(d.sensordata), actuator_force=t(d.actuator_force))
        self._ctrl, self._xfrc, self._warm = t(d.ctrl), t(d.xfrc_applied), t(d.qacc_warmstart)
        self._friction, self._mass = t(self.m.geom_friction), t(self.m.body_mass)
        self._inertia = t(self.m.body_inertia)
        self._nominal_mass = torch.tensor(model.body_mass, dtype=torch.float32, device=self.device)
        self._nominal_inertia = torch.tensor(model.body_inertia, dtype=torch.float32, device=self.device)
        self._graphs: dict[int, object] = {}  # substep count -> captured CUDA graph (latency splits a step)

    def _substeps(self, n: int) -> None:
        """n physics steps, then the position/velocity stages at the new state (a CUDA graph on GPUs)."""
        wp, mjw, m, d = self._wp, self._mjw, self.m, self.d

        def run():
            for _ in range(n):
                mjw.step(m, d)
            mjw.fwd_position(m, d)
            mjw.sensor_pos(m, d)
            mjw.fwd_velocity(m, d)
            mjw.sensor_vel(m, d)

        with wp.ScopedDevice(self.wp_device):
            if self.device.type != "cuda":
                return run()
            if n not in self._graphs:
                with wp.ScopedCapture() as capture:
                    run()
                self._graphs[n] = capture.graph
            wp.capture_launch(self._graphs[n])

    def step(self, targets: torch.Tensor, nsubsteps: int) -> torch.Tensor:
        self._ctrl.copy_(targets.to(self._ctrl))
        self._substeps(int(nsubsteps))
        s = self.state
        return ~(torch.isfinite(s.qpos).all(dim=1) & torch.isfinite(s.qvel).all(dim=1)
                 & (s.qvel.abs() < 1e4).all(dim=1))

    def reset(self, env_ids: torch.Tensor, qpos: torch.Tensor, qvel: torch.Tensor) -> None:
        ids = _ids(env_ids).to(self.device)
        if len(ids) == 0:
            return
        s = self.state
        keep = {"sensordata": s.sensordata.clone(), "actuator_force": s.actuator_force.clone()}
        s.qpos[ids] = qpos.to(s.qpos)
        s.qvel[ids] = qvel.to(s.qvel)
        self._ctrl[ids] = qpos.to(s.qpos)[:, self.model.nq - self.model.nu:]
        self._warm[ids] = 0.0
        with self._wp.ScopedDevice(self.wp_device):
            self._mjw.forward(self.m, self.d)
        others = torch.ones(self.num_envs, dtype=torch.bool, device=self.device)
        others[ids] = False
        for name, before in keep.items():  # forward() ran on every world: the others keep their outputs
            getattr(s, name)[others] = before[others]

    def add_qvel(self, env_ids: torch.Tensor, delta: torch.Tensor) -> None:
        ids = _ids(env_ids).to(self.device)
        self.state.qvel[ids] += delta.to(self.state.qvel)

    def set_external_wrench(self, body_ids: torch.Tensor, wrench: torch.Tensor) -> None:
        self._xfrc[:, _ids(body_ids).to(self.device)] = wrench.to(self._xfrc)

    def set_geom_friction(self, env_ids: torch.Tensor, geom_ids: torch.Tensor, friction: torch.Tensor) -> None:
        ids, geoms = _ids(env_ids).to(self.device), _ids(geom_ids).to(self.device)
        self._friction[ids[:, None], geoms[None, :], 0] = friction.to(self._friction)

    def set_body_mass(self, env_ids: torch.Tensor, body_id: int, mass: torch.Tensor) -> None:
        ids = _ids(env_ids).to(self.device)
        mass = mass.to(self._mass)
        self._mass[ids, body_id] = mass
        nominal = float(self._nominal_mass[body_id])
        scale = mass / nominal if nominal > 0 else torch.zeros_like(mass)
        self._inertia[ids, body_id] = self._nominal_inertia[body_id] * scale.unsqueeze(-1)
        with self._wp.ScopedDevice(self.wp_device):
            self._mjw.set_const(self.m, self.d)

    def get_model(self, env_id: int) -> mujoco.MjModel:
        """The host model with env ``env_id``'s randomized friction and masses."""
        out = copy.copy(self.model)
        out.geom_friction[:] = self._friction[env_id].cpu().numpy()
        out.body_mass[:] = self._mass[env_id].cpu().numpy()
        out.body_inertia[:] = self._inertia[env_id].cpu().numpy()
        return out

    def get_data(self, env_id: int) -> mujoco.MjData:
        """A host MjData of env ``env_id`` (its state, kinematics recomputed)."""
        model = self.get_model(env_id)
        data = mujoco.MjData(model)
        data.qpos[:] = self.state.qpos[env_id].cpu().numpy()
        data.qvel[:] = self.state.qvel[env_id].cpu().numpy()
        data.ctrl[:] = self._ctrl[env_id].cpu().numpy()
        mujoco.mj_forward(model, data)
        return data
