"""Domain randomization (docs/design.md, "Domain randomization"), paper table 6, as event terms listed in
``env.randomization.terms`` (name -> function or class, mode, parameters; ``envs.env_cfg.EventTermCfg``
describes the modes) and the manager that runs them. A function term is ``f(env, ids, **params)`` for the envs
``ids``; a class term (state between calls) is built once as ``C(env, **params)`` and called as
``term(env, ids)``, and its ``reset(env, ids)``, if it has one, runs at every reset of ``ids`` whatever its
mode. What the terms applied is kept in ``RandomizedState`` (``env.randomized``), which the privileged
observations report.

The default terms (their parameters are the section's settings, ``envs.env_cfg.RANDOMIZATION_SETTINGS``):
at reset, per env (action_latency in post_reset mode, after the env's new state; the others before it)
    foot_friction   mu_s,f ~ U(0.5, 1.2) per foot   (MuJoCo's sliding friction); mu_d,f ~ U(0.3, 1.2) recorded
                    only (MuJoCo has a single coefficient)
    ee_payload      m_ee ~ U(0, 1.8) kg, a point mass at the flange (m_ee = 0 with probability
                    zero_probability, 0 by default)
    torso_mass      m_torso + dm,  dm ~ U(-10, 10) kg (inertia scaled with the mass)
    action_latency  U{low..high} extra control steps of action latency (listed with latency_steps)
in on/off intervals (random on and off durations, step mode), world frame, at the body's centre of mass:
    torso_wrench    F ~ U(-50, 50) N per axis,  T ~ U(-20, 20) N m per axis
    ee_force        F ~ U(-3, 3) N per axis
every U(4, 8) s (interval mode):
    push            a velocity change of the torso, dv ~ U(-0.2, 0.2) m/s, dw ~ U(-0.2, 0.2) rad/s per axis
                    (world frame); with ``lin_speed`` = p instead dv = p (cos phi, sin phi, 0), phi ~ U(0, 2 pi)
Every draw is from the env's generator, term after term in list order. An interval timer runs out at the control
step nearest its time (within dt / 2: float32 sums of dt miss zero by up to ~1e-5 s, so a push every 3 s would
otherwise come a step late); the wrench timers (random durations) at or below 1e-6 s. A welded torso
(fixed-base task) takes no torso mass, wrench or push. A range of null (friction) keeps the model's value, a zero
range the nominal one: an evaluation's perturbation (``envs.eval.perturb``) is this randomization with every
other range at its nominal value.
"""

from __future__ import annotations

import math
import sys
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import torch

from .. import lie
from ..env_cfg import Range, RandomizationCfg, check_steps_range
from .terms import Term, TermManager

if TYPE_CHECKING:
    from ..env import LocoManipEnv

WRENCH_SWITCH_S = 1e-6  # [s] an on/off timer at or below this switches


def uniform(shape, low: float, high: float, gen: torch.Generator, device) -> torch.Tensor:
    """U(low, high) samples."""
    return low + (high - low) * torch.rand(shape, generator=gen, device=device)


class OnOff:
    """An on/off disturbance per env: ``value`` while on, zero while off; ``time_left`` [s] to the switch."""

    def __init__(self, num_envs: int, dim: int, device):
        self.value = torch.zeros(num_envs, dim, device=device)
        self.on = torch.zeros(num_envs, dtype=torch.bool, device=device)
        self.time_left = torch.zeros(num_envs, device=device)


class RandomizedState:
    """The values the randomization applied, per env (N envs): what the privileged observations report."""

    def __init__(self, backend, foot_geoms: torch.Tensor, base_body: int):
        n, device = backend.num_envs, backend.device
        self.nominal_friction = float(backend.model.geom_friction[int(foot_geoms[0]), 0])
        self.nominal_torso_mass = float(backend.model.body_mass[base_body])
        self.friction = torch.full((n, len(foot_geoms)), self.nominal_friction, device=device)  # per foot
        self.dynamic_friction = self.friction.clone()
        self.torso_mass_delta = torch.zeros(n, device=device)  # [kg]
        self.ee_mass = torch.zeros(n, device=device)  # [kg]
        self.torso_wrench = OnOff(n, 6, device)  # world frame (force, torque)
        self.ee_force = OnOff(n, 3, device)  # world frame
        self.push = torch.zeros(n, 6, device=device)  # last push (world frame)
        self.push_age = torch.full((n,), 1e9, device=device)  # [s] since the last push

    def reset(self, ids: torch.Tensor) -> None:
        """A new episode of ``ids``: the disturbances off, no push yet."""
        for interval in (self.torso_wrench, self.ee_force):
            interval.on[ids], interval.value[ids] = False, 0.0
        self.push[ids], self.push_age[ids] = 0.0, 1e9

    def advance(self, dt: float) -> None:
        self.push_age += dt


# ------------------------------------------------------------------------------------------ at reset
def foot_friction(env: "LocoManipEnv", ids: torch.Tensor, static_range: Range | None,
                  dynamic_range: Range | None = None) -> None:
    """Static friction per foot ~ U(static_range) (null: the model's), the sliding friction of the foot geoms;
    dynamic ~ U(dynamic_range), recorded only (null: equal to the static)."""
    s, n, feet = env.randomized, len(ids), len(env.scene.foot_geoms)
    nominal = s.nominal_friction
    static = uniform((n, feet), *(static_range or (nominal, nominal)), env.gen, env.device)
    dynamic = static.clone() if dynamic_range is None else uniform((n, feet), *dynamic_range, env.gen, env.device)
    s.friction[ids], s.dynamic_friction[ids] = static, dynamic
    env.backend.set_geom_friction(ids, env.scene.foot_geoms, s.friction[ids])


def ee_payload(env: "LocoManipEnv", ids: torch.Tensor, mass_range: Range, zero_probability: float = 0.0) -> None:
    """A point mass at the EE payload body: 0 with probability ``zero_probability``, else ~ U(mass_range) [kg]."""
    n, s = len(ids), env.randomized
    mass = uniform((n,), *mass_range, env.gen, env.device)
    if zero_probability > 0.0:
        mass = torch.where(torch.rand((n,), generator=env.gen, device=env.device) < zero_probability, 0.0, mass)
    s.ee_mass[ids] = mass
    env.backend.set_body_mass(ids, env.scene.ee_payload_body, s.ee_mass[ids])


def torso_mass(env: "LocoManipEnv", ids: torch.Tensor, delta_range: Range) -> None:
    """The torso's mass changed by ~ U(delta_range) [kg] (its inertia scaled with it)."""
    if not env.scene.floating_base:
        return
    s = env.randomized
    s.torso_mass_delta[ids] = uniform((len(ids),), *delta_range, env.gen, env.device)
    env.backend.set_body_mass(ids, env.scene.base_body, s.nominal_torso_mass + s.torso_mass_delta[ids])


class ActionLatency:
    """Extra action latency per env: U{low..high} whole control steps (``steps``) drawn at its reset, on top of
    ``env.actions.latency_steps`` (mdp.actions.TargetDelay, widened to the largest draw when built)."""

    def __init__(self, env: "LocoManipEnv", steps: tuple[int, int]):
        check_steps_range(steps, "randomization term ActionLatency: steps")
        self.low, self.high = int(steps[0]), int(steps[1])
        env.target_delay.widen(self.high)

    def __call__(self, env: "LocoManipEnv", ids: torch.Tensor) -> None:
        extra = torch.randint(self.low, self.high + 1, (len(ids),), generator=env.gen, device=env.device)
        env.target_delay.set_extra(ids, extra)


# ------------------------------------------------------------------------------------ disturbances
class _OnOffWrench(ABC):
    """A wrench switched on and off per env: off for ~ U(off_range_s) [s] from the reset, then on for
    ~ U(on_range_s) with a new value, off again for ~ U(off_range_s), ...; applied at its body every step."""

    def __init__(self, env: "LocoManipEnv", body: int, interval: OnOff, on_range_s: Range, off_range_s: Range):
        self.body, self.interval = torch.tensor([body], device=env.device), interval
        self.on_range_s, self.off_range_s = on_range_s, off_range_s

    @abstractmethod
    def sample(self, env: "LocoManipEnv", n: int) -> torch.Tensor:
        """(n, 6) or (n, 3) new values, world frame."""

    def reset(self, env: "LocoManipEnv", ids: torch.Tensor) -> None:
        self.interval.time_left[ids] = uniform((len(ids),), *self.off_range_s, env.gen, env.device)

    def __call__(self, env: "LocoManipEnv", ids: torch.Tensor) -> None:
        """Count down; switch expired disturbances on (new value) or off; apply the wrench."""
        interval = self.interval
        interval.time_left -= env.step_dt
        due = (interval.time_left <= WRENCH_SWITCH_S).nonzero().squeeze(-1)
        if len(due):
            n, turn_on = len(due), ~interval.on[due]
            interval.value[due] = torch.where(turn_on.unsqueeze(-1), self.sample(env, n), 0.0)
            on_time = uniform((n,), *self.on_range_s, env.gen, env.device)
            off_time = uniform((n,), *self.off_range_s, env.gen, env.device)
            interval.time_left[due] = torch.where(turn_on, on_time, off_time)
            interval.on[due] = turn_on
        wrench = torch.zeros(env.num_envs, 1, 6, device=env.device)
        wrench[:, 0, :interval.value.shape[1]] = interval.value
        env.backend.set_external_wrench(self.body, wrench)


class TorsoWrench(_OnOffWrench):
    """A torso force ~ U(+-force) [N] and torque ~ U(+-torque) [N m] per axis (world frame) in on/off intervals;
    none on a welded torso (its timer still runs from each reset)."""

    def __init__(self, env: "LocoManipEnv", force: float, torque: float, on_range_s: Range, off_range_s: Range):
        super().__init__(env, env.scene.base_body, env.randomized.torso_wrench, on_range_s, off_range_s)
        self.force, self.torque = force, torque

    def sample(self, env: "LocoManipEnv", n: int) -> torch.Tensor:
        force = uniform((n, 3), -self.force, self.force, env.gen, env.device)
        torque = uniform((n, 3), -self.torque, self.torque, env.gen, env.device)
        return torch.cat((force, torque), dim=-1)

    def __call__(self, env: "LocoManipEnv", ids: torch.Tensor) -> None:
        if env.scene.floating_base:
            super().__call__(env, ids)


class EeForce(_OnOffWrench):
    """A force ~ U(+-force) [N] per axis (world frame) at the EE payload body in on/off intervals."""

    def __init__(self, env: "LocoManipEnv", force: float, on_range_s: Range, off_range_s: Range):
        super().__init__(env, env.scene.ee_payload_body, env.randomized.ee_force, on_range_s, off_range_s)
        self.force = force

    def sample(self, env: "LocoManipEnv", n: int) -> torch.Tensor:
        return uniform((n, 3), -self.force, self.force, env.gen, env.device)


def push(env: "LocoManipEnv", ids: torch.Tensor, lin_vel: float, ang_vel: float,
         lin_speed: float | None = None) -> None:
    """A velocity change of the torso: linear ~ U(+-lin_vel) per axis (or ``lin_speed`` in a random horizontal
    direction), angular ~ U(+-ang_vel) per axis, world frame; the free joint's angular velocity takes it in the
    body frame."""
    if not env.scene.floating_base:
        return
    n, gen, dev = len(ids), env.gen, env.device
    if lin_speed is None:
        lin = uniform((n, 3), -lin_vel, lin_vel, gen, dev)
    else:
        phi = uniform((n,), 0.0, 2.0 * math.pi, gen, dev)
        lin = lin_speed * torch.stack((phi.cos(), phi.sin(), torch.zeros_like(phi)), dim=-1)
    change = torch.cat((lin, uniform((n, 3), -ang_vel, ang_vel, gen, dev)), dim=-1)
    delta = torch.zeros(n, env.backend.model.nv, device=dev)
    delta[:, :3] = change[:, :3]
    delta[:, 3:6] = lie.quat_apply_inv(env.robot.base_quat_w[ids], change[:, 3:])
    env.backend.add_qvel(ids, delta)
    env.randomized.push[ids], env.randomized.push_age[ids] = change, 0.0


# --------------------------------------------------------------------------------------- the manager
class EventManager(TermManager):
    """Runs the randomization terms (none when ``enabled`` is false): ``startup`` once, ``reset(ids)`` and
    ``post_reset(ids)`` at stage 7, ``step`` at stage 1; keeps each interval term's per-env timer
    (``time_left``)."""

    module = sys.modules[__name__]
    takes_classes = True
    supplied = ("ids",)

    def __init__(self, cfg: RandomizationCfg, env: "LocoManipEnv"):
        super().__init__()
        self.env = env
        for name, term in (cfg.effective_terms() if cfg.enabled else {}).items():
            self.add(name, term, f"randomization.terms.{name}", env=env)
        self.time_left = {t.name: torch.zeros(env.num_envs, device=env.device)
                          for t in self.terms if t.cfg.mode == "interval"}
        self._all = torch.arange(env.num_envs, device=env.device)

    def _run(self, term: Term, ids: torch.Tensor) -> None:
        term.func(self.env, ids, **term.params)

    def _next_time(self, term: Term, ids: torch.Tensor) -> None:
        self.time_left[term.name][ids] = uniform((len(ids),), *term.cfg.interval_range_s, self.env.gen,
                                                 self.env.device)

    def startup(self) -> None:
        for term in self.terms:
            if term.cfg.mode == "startup":
                self._run(term, self._all)

    def reset(self, ids: torch.Tensor) -> dict:
        """New episodes of ``ids``: in list order, each interval term's next time, each class term's reset, each
        reset term."""
        if not self.terms or len(ids) == 0:
            return {}
        self.env.randomized.reset(ids)
        for term in self.terms:
            if term.cfg.mode == "interval":
                self._next_time(term, ids)
            if hasattr(term.func, "reset"):
                term.func.reset(self.env, ids)
            if term.cfg.mode == "reset":
                self._run(term, ids)
        return {}

    def post_reset(self, ids: torch.Tensor) -> None:
        """The post_reset terms of the new episodes of ``ids``, in list order."""
        for term in self.terms:
            if term.cfg.mode == "post_reset" and len(ids):
                self._run(term, ids)

    def step(self) -> None:
        """Stage 1: in list order, each step term, and each interval term for the envs whose timer ran out."""
        if not self.terms:
            return
        dt = self.env.step_dt
        self.env.randomized.advance(dt)
        for term in self.terms:
            if term.cfg.mode == "step":
                self._run(term, self._all)
            elif term.cfg.mode == "interval":
                time_left = self.time_left[term.name]
                time_left -= dt
                due = (time_left <= 0.5 * dt).nonzero().squeeze(-1)
                if len(due):
                    self._run(term, due)
                    self._next_time(term, due)
