"""Actions (docs/design.md, "Actions"): joint position offsets from the CURRENT joint positions.

    a = one value per actuated joint                     (actuator order, the robot description's joint_names)
    q_target = clip(q_t + s * clamp(a / sigma_a, -c, c), q_min, q_max)

with per-joint scale s (``arm_scale`` for the description's arm joints -- one value, or one per arm joint --
``leg_scale`` for the others) and per-joint clamp c (``clamp`` by joint selection, 1 where not named). The
simulator's PD servos track q_target for the ``decimation`` substeps of the control step. With ``hold_arm``
the arm joints' targets are their default positions q_0 and their actions are replaced by 0 before anything
sees them (observations, action-rate rewards): a legs-only policy with the same 18-d interface.

Action latency (``TargetDelay``, ``actions.latency_steps`` k and ``latency_substeps`` s): the targets reach the
drives D = k * decimation + s physics substeps after they are computed. Substep i of control step t (substep
n = t * decimation + i overall) holds the targets of control step floor((n - D) / decimation):
    i <  s:  q_target(t - k - 1)        i >= s:  q_target(t - k)
Before an env's first targets arrive its drives hold the joint positions it was reset to. Each env may have
``extra`` steps of its own on top of k (the randomization term ``action_latency``, drawn at its reset): its
substeps hold q_target(t - k - extra - 1) and q_target(t - k - extra), a gather per env, still two physics calls
per step.

A broken policy output -- non-finite, or |a| > ACTION_LIMIT sigma_a anywhere (a Gaussian policy's samples
stay within a few std of means of order sigma_a) -- is a divergence of its env (``bad_actions``): the env
replaces it by 0 for that step and resets the env. Every other action is observed as it was (raw: clipping
the observed a_{t-1} to the clamp range loses what the policy did and measurably slows learning,
``tests/multicritic_ppo/test_learning.py`` failed with it) and moves the joints by the clamp.
"""

from __future__ import annotations

import torch

from ..env_cfg import ActionsCfg

ACTION_LIMIT = 100.0  # [sigma_a] larger actions are a broken policy output


def bad_actions(actions: torch.Tensor, sigma: float) -> torch.Tensor:
    """(N,) envs whose action (N, A) is non-finite or beyond ACTION_LIMIT sigma in some component."""
    return ~(torch.isfinite(actions) & (actions.abs() <= ACTION_LIMIT * sigma)).all(dim=-1)


class JointOffsetAction:
    """Maps policy actions to joint position targets."""

    def __init__(self, cfg: ActionsCfg, arm_ids: torch.Tensor, lower: torch.Tensor, upper: torch.Tensor,
                 default_pos: torch.Tensor | None = None, clamp: list[float] | None = None):
        """``default_pos`` (J,): q_0, the held joints' targets (required with ``cfg.hold_arm`` and with
        a ``default`` reference); ``clamp`` (J,): each joint's c (None: 1 everywhere; ``cfg.clamp`` resolved by
        ``RobotDescription.joint_values``)."""
        self.sigma = cfg.sigma
        self.clamp = torch.ones(lower.shape, device=lower.device) if clamp is None else torch.tensor(
            clamp, dtype=lower.dtype, device=lower.device)  # (J,) c
        scale = torch.full(lower.shape, cfg.leg_scale, device=lower.device)
        arm_scale = torch.as_tensor(cfg.arm_scale, dtype=scale.dtype, device=scale.device)
        n_arm = scale[arm_ids].numel()  # arm_ids: a slice or an index tensor
        if arm_scale.dim() == 1 and arm_scale.shape[0] != n_arm:
            raise ValueError(f"env.actions.arm_scale has {arm_scale.shape[0]} values for {n_arm} arm joints")
        scale[arm_ids] = arm_scale
        self.scale, self.lower, self.upper = scale, lower, upper
        self.held = torch.zeros(lower.shape, dtype=torch.bool, device=lower.device)  # (J,) joints held at q_0
        if cfg.hold_arm:
            if default_pos is None:
                raise ValueError("env.actions.hold_arm needs the default joint positions")
            self.held[arm_ids] = True
        self.from_default = torch.full(lower.shape, cfg.leg_reference == "default", device=lower.device)
        self.from_default[arm_ids] = cfg.arm_reference == "default"  # (J,) joints offset from q_0
        if self.from_default.any() and default_pos is None:
            raise ValueError("a default env.actions.leg_reference / arm_reference needs the default joint positions")
        self.default_pos = default_pos

    def reference(self, joint_pos: torch.Tensor) -> torch.Tensor:
        """q_ref (N, J): ``joint_pos``, or the default pose for the joints offset from it."""
        return torch.where(self.from_default, self.default_pos, joint_pos) if self.from_default.any() else joint_pos

    def observed(self, actions: torch.Tensor) -> torch.Tensor:
        """``actions`` (N, J) as the env keeps them: the held joints' components replaced by 0."""
        return actions.masked_fill(self.held, 0.0) if self.held.any() else actions

    def targets(self, actions: torch.Tensor, joint_pos: torch.Tensor) -> torch.Tensor:
        """Joint position targets (N, J) for ``actions`` (N, J) at the current ``joint_pos``."""
        offset = self.scale * torch.clamp(actions / self.sigma, -self.clamp, self.clamp)
        targets = torch.clamp(self.reference(joint_pos) + offset, self.lower, self.upper)
        return torch.where(self.held, self.default_pos, targets) if self.held.any() else targets

    def actions_for(self, targets: torch.Tensor, joint_pos: torch.Tensor) -> torch.Tensor:
        """The actions (N, J) whose targets are ``targets`` at ``joint_pos``: a = sigma clamp((q* - q_ref) / s, -c, c)
        (a target further than c s from q_ref becomes q_ref +- c s), for controllers that compute joint targets; a
        held joint's target is q_0 whatever its action (0 here)."""
        offset = targets - self.reference(joint_pos)
        return self.observed(self.sigma * torch.clamp(offset / self.scale, -self.clamp, self.clamp))


class TargetDelay:
    """The queue of computed targets between the policy and the drives (N envs, J joints)."""

    def __init__(self, steps: int, substeps: int, decimation: int, num_envs: int, num_joints: int, device,
                 max_extra: int = 0):
        """``max_extra``: the most extra steps of any env (``set_extra``; ``widen`` raises it)."""
        if not 0 <= substeps < decimation:
            raise ValueError(f"env.actions.latency_substeps must be in [0, decimation = {decimation}), got {substeps}")
        self.steps, self.substeps, self.decimation = steps, substeps, decimation
        self.num_envs, self.num_joints, self.device = num_envs, num_joints, device
        self.extra = torch.zeros(num_envs, dtype=torch.long, device=device)  # per env: its extra steps
        self._envs = torch.arange(num_envs, device=device)
        self.widen(max_extra)

    def widen(self, max_extra: int) -> None:
        """Room for ``max_extra`` extra steps per env (before the first step: the queue restarts empty)."""
        self.max_extra = max_extra
        # queue[j] = targets computed j control steps ago (j = 0: this step), j = 0 .. k + max_extra + 1
        self.queue = torch.zeros(self.steps + max_extra + 2, self.num_envs, self.num_joints, device=self.device)

    @property
    def delayed(self) -> bool:
        return self.steps > 0 or self.substeps > 0 or self.max_extra > 0

    def set_extra(self, ids: torch.Tensor, extra: torch.Tensor) -> None:
        """Envs ``ids`` have ``extra`` (n,) extra steps (0 .. max_extra) from now on."""
        if len(extra) and (extra.min() < 0 or extra.max() > self.max_extra):
            raise ValueError(f"extra latency steps must be in [0, {self.max_extra}]")
        self.extra[ids] = extra

    def reset(self, ids: torch.Tensor, joint_pos: torch.Tensor) -> None:
        """Envs ``ids`` hold ``joint_pos`` (n, J) until their first delayed targets arrive (their extra steps
        stay: ``set_extra``)."""
        if self.delayed:  # without latency the queue is never read
            self.queue[:, ids] = joint_pos

    def push(self, targets: torch.Tensor) -> list[tuple[torch.Tensor, int]]:
        """Queue this step's ``targets`` (N, J); the (targets, number of substeps) to apply in order."""
        if not self.delayed:
            return [(targets, self.decimation)]
        self.queue = torch.cat((targets.unsqueeze(0), self.queue[:-1]))
        if self.max_extra:
            k = self.steps + self.extra
            late, on_time = self.queue[k + 1, self._envs], self.queue[k, self._envs]
        else:
            late, on_time = self.queue[self.steps + 1], self.queue[self.steps]
        segments = [(late, self.substeps), (on_time, self.decimation - self.substeps)]
        return [(t, n) for t, n in segments if n > 0]
