"""Domain randomization (docs/design.md, "Domain randomization"), paper table 6: sampling functions, one per
distribution, and the ``Randomizer`` that applies them through the physics backend and keeps the applied
values, which are what the privileged observations report.

At reset, per env:
    foot static friction    mu_s,f ~ U(0.5, 1.2) per foot   (MuJoCo's sliding friction)
    foot dynamic friction   mu_d,f ~ U(0.3, 1.2) per foot   (recorded only: MuJoCo has a single coefficient)
    torso mass              m_torso + dm,  dm ~ U(-10, 10) kg (inertia scaled with the mass)
    EE payload              m_ee ~ U(0, 1.8) kg, a point mass at the flange (m_ee = 0 with probability
                            ee_mass_zero_prob, 0 by default)
The push timer expires at the control step nearest its interval (within dt / 2: float32 sums of dt miss zero by
up to ~1e-5 s, so a push every 3 s would otherwise come a step late); the wrench timers (random durations) at
or below 1e-6 s.
In intervals (random on/off durations), world frame, at the body's centre of mass:
    torso force  F ~ U(-50, 50) N per axis,  torso torque  T ~ U(-20, 20) N m per axis
    EE force     F ~ U(-3, 3) N per axis
Pushes every U(4, 8) s: a velocity change of the torso, dv ~ U(-0.2, 0.2) m/s, dw ~ U(-0.2, 0.2) rad/s per
axis (world frame); with ``push_lin_speed`` = p instead dv = p (cos phi, sin phi, 0), phi ~ U(0, 2 pi).
A range of null (friction) keeps the model's value, a zero range the nominal one: an evaluation's
perturbation (``envs.eval.perturb``) is this randomization with every other range at its nominal value.
"""

from __future__ import annotations

import math

import torch

from .. import lie
from ..env_cfg import RandomizationCfg
from ..physics import PhysicsBackend


def uniform(shape, low: float, high: float, gen: torch.Generator, device) -> torch.Tensor:
    """U(low, high) samples."""
    return low + (high - low) * torch.rand(shape, generator=gen, device=device)


def sample_foot_friction(n: int, feet: int, cfg: RandomizationCfg, nominal: float, gen, device
                         ) -> tuple[torch.Tensor, torch.Tensor]:
    """Static and dynamic friction per foot (n, feet) each; a null range is the model's ``nominal`` value
    (a null dynamic range: the static values)."""
    static = uniform((n, feet), *(cfg.foot_friction or (nominal, nominal)), gen, device)
    if cfg.foot_dynamic_friction is None:
        return static, static.clone()
    return static, uniform((n, feet), *cfg.foot_dynamic_friction, gen, device)


def sample_torso_mass_delta(n: int, cfg: RandomizationCfg, gen, device) -> torch.Tensor:
    return uniform((n,), *cfg.torso_mass_delta, gen, device)


def sample_ee_mass(n: int, cfg: RandomizationCfg, gen, device) -> torch.Tensor:
    """m_ee = 0 with probability ``ee_mass_zero_prob``, else U(ee_mass)."""
    mass = uniform((n,), *cfg.ee_mass, gen, device)
    if cfg.ee_mass_zero_prob > 0.0:
        mass = torch.where(torch.rand((n,), generator=gen, device=device) < cfg.ee_mass_zero_prob, 0.0, mass)
    return mass


def sample_torso_wrench(n: int, cfg: RandomizationCfg, gen, device) -> torch.Tensor:
    """(n, 6) = force U(+-torso_force), torque U(+-torso_torque)."""
    force = uniform((n, 3), -cfg.torso_force, cfg.torso_force, gen, device)
    torque = uniform((n, 3), -cfg.torso_torque, cfg.torso_torque, gen, device)
    return torch.cat((force, torque), dim=-1)


def sample_ee_force(n: int, cfg: RandomizationCfg, gen, device) -> torch.Tensor:
    return uniform((n, 3), -cfg.ee_force, cfg.ee_force, gen, device)


def sample_push(n: int, cfg: RandomizationCfg, gen, device) -> torch.Tensor:
    """(n, 6) = linear U(+-push_lin_vel) (or push_lin_speed in a random horizontal direction), angular
    U(+-push_ang_vel) velocity changes, world frame."""
    if cfg.push_lin_speed is None:
        lin = uniform((n, 3), -cfg.push_lin_vel, cfg.push_lin_vel, gen, device)
    else:
        phi = uniform((n,), 0.0, 2.0 * math.pi, gen, device)
        lin = cfg.push_lin_speed * torch.stack((phi.cos(), phi.sin(), torch.zeros_like(phi)), dim=-1)
    ang = uniform((n, 3), -cfg.push_ang_vel, cfg.push_ang_vel, gen, device)
    return torch.cat((lin, ang), dim=-1)


class _Interval:
    """An on/off disturbance per env: ``value`` while on, zero while off; durations ~ U(range)."""

    def __init__(self, num_envs: int, dim: int, device):
        self.value = torch.zeros(num_envs, dim, device=device)
        self.on = torch.zeros(num_envs, dtype=torch.bool, device=device)
        self.time_left = torch.zeros(num_envs, device=device)


class Randomizer:
    """Applies the randomization and holds the values applied (N envs)."""

    def __init__(self, cfg: RandomizationCfg, backend: PhysicsBackend, foot_geoms: torch.Tensor, base_body: int,
                 ee_body: int, floating_base: bool, dt: float, gen: torch.Generator):
        self.cfg, self.backend, self.dt, self.gen = cfg, backend, dt, gen
        self.foot_geoms, self.base_body, self.ee_body = foot_geoms, base_body, ee_body
        self.floating_base = floating_base
        n, device = backend.num_envs, backend.device
        self.device = device
        nominal_mu = float(backend.model.geom_friction[int(foot_geoms[0]), 0])
        self.nominal_friction = nominal_mu
        self.nominal_torso_mass = float(backend.model.body_mass[base_body])
        self.friction = torch.full((n, len(foot_geoms)), nominal_mu, device=device)  # per foot
        self.dynamic_friction = self.friction.clone()
        self.torso_mass_delta = torch.zeros(n, device=device)  # [kg]
        self.ee_mass = torch.zeros(n, device=device)  # [kg]
        self.torso_wrench = _Interval(n, 6, device)  # world frame (force, torque)
        self.ee_force = _Interval(n, 3, device)  # world frame
        self.push = torch.zeros(n, 6, device=device)  # last push (world frame)
        self.push_age = torch.full((n,), 1e9, device=device)  # [s] since the last push
        self.push_time_left = torch.zeros(n, device=device)
        self._wrench_bodies = torch.tensor([base_body, ee_body], device=device)

    def reset(self, ids: torch.Tensor) -> None:
        """New per-episode parameters and disturbance timers for ``ids``."""
        if not self.cfg.enabled or len(ids) == 0:
            return
        cfg, gen, dev, n = self.cfg, self.gen, self.device, len(ids)
        feet = len(self.foot_geoms)
        self.friction[ids], self.dynamic_friction[ids] = sample_foot_friction(n, feet, cfg, self.nominal_friction, gen, dev)
        self.backend.set_geom_friction(ids, self.foot_geoms, self.friction[ids])
        self.ee_mass[ids] = sample_ee_mass(n, cfg, gen, dev)
        self.backend.set_body_mass(ids, self.ee_body, self.ee_mass[ids])
        if self.floating_base:
            self.torso_mass_delta[ids] = sample_torso_mass_delta(n, cfg, gen, dev)
            self.backend.set_body_mass(ids, self.base_body, self.nominal_torso_mass + self.torso_mass_delta[ids])
        for interval in (self.torso_wrench, self.ee_force):
            interval.on[ids], interval.value[ids] = False, 0.0
            interval.time_left[ids] = uniform((n,), *cfg.wrench_off_range, gen, dev)
        self.push[ids], self.push_age[ids] = 0.0, 1e9
        self.push_time_left[ids] = uniform((n,), *cfg.push_interval_range, gen, dev)

    def _advance(self, interval: _Interval, sample) -> None:
        """Count down; switch expired disturbances on (new value) or off."""
        interval.time_left -= self.dt
        due = (interval.time_left <= 1e-6).nonzero().squeeze(-1)
        if len(due) == 0:
            return
        cfg, n = self.cfg, len(due)
        turn_on = ~interval.on[due]
        interval.value[due] = torch.where(turn_on.unsqueeze(-1), sample(n, cfg, self.gen, self.device), 0.0)
        on_time = uniform((n,), *cfg.wrench_on_range, self.gen, self.device)
        off_time = uniform((n,), *cfg.wrench_off_range, self.gen, self.device)
        interval.time_left[due] = torch.where(turn_on, on_time, off_time)
        interval.on[due] = turn_on

    def step(self, base_quat_w: torch.Tensor) -> None:
        """Stage 1: update the interval disturbances, apply the wrenches, push the envs that are due."""
        if not self.cfg.enabled:
            return
        if self.floating_base:  # a welded torso takes no torso disturbances
            self._advance(self.torso_wrench, sample_torso_wrench)
        self._advance(self.ee_force, sample_ee_force)
        wrench = torch.zeros(self.backend.num_envs, 2, 6, device=self.device)
        wrench[:, 0] = self.torso_wrench.value
        wrench[:, 1, :3] = self.ee_force.value
        self.backend.set_external_wrench(self._wrench_bodies, wrench)
        self.push_age += self.dt
        self.push_time_left -= self.dt
        due = (self.push_time_left <= 0.5 * self.dt).nonzero().squeeze(-1)
        if len(due) and self.floating_base:
            self._push(due, base_quat_w[due])

    def _push(self, ids: torch.Tensor, base_quat_w: torch.Tensor) -> None:
        """Velocity change of the torso: world linear, angular mapped to the body frame of qvel[3:6]."""
        n, cfg = len(ids), self.cfg
        push = sample_push(n, cfg, self.gen, self.device)
        delta = torch.zeros(n, self.backend.model.nv, device=self.device)
        delta[:, :3] = push[:, :3]
        delta[:, 3:6] = lie.quat_apply_inv(base_quat_w, push[:, 3:])
        self.backend.add_qvel(ids, delta)
        self.push[ids], self.push_age[ids] = push, 0.0
        self.push_time_left[ids] = uniform((n,), *cfg.push_interval_range, self.gen, self.device)
