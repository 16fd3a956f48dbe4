"""Multi-critic PPO (docs/design.md, "Multi-critic PPO"), paper sec. 3.4, as a subclass of rsl-rl's ``PPO``
(rsl-rl-lib 6.1).

Rewards come in G groups (the env's ``extras["reward_groups"]``, (N, G)); critic g estimates V_g. Per
group g, with d_t = 1 if the episode ended at t:
    time-out bootstrap   r_t,g <- r_t,g + gamma V_g(s_t)                  (only where the episode timed out)
    TD error             delta_t,g = r_t,g + gamma (1 - d_t) V_g(s_t+1) - V_g(s_t)
    GAE                  A_t,g = delta_t,g + gamma lambda (1 - d_t) A_t+1,g
    return (target)      R_t,g = A_t,g + V_g(s_t)
    normalisation        A~_t,g = (A_t,g - mean(A_g)) / (std(A_g) + 1e-8)    over the whole batch
    total advantage      A_t = sum_g w_g A~_t,g       w_g = 1: the paper's plain sum (``group_weights`` by name)
Policy loss: the clipped surrogate on A_t. Value loss: the SUM over critics of each critic's clipped value
loss, L_V = sum_g mean_b max((V_g - R_g)^2, (V_g,old + clip(V_g - V_g,old, +-eps) - R_g)^2).
Loss = L_surrogate + value_loss_coef * L_V - entropy_coef * entropy. With one group this is exactly
rsl-rl's PPO (tests/multicritic_ppo/test_ppo.py checks the losses and parameters are identical).

What is overridden, and why (the rest -- ``act``, ``update``, the adaptive learning rate, mixed precision,
gradient clipping and all-reduce, ``save`` / ``load``, ``construct_algorithm`` -- is rsl-rl's own code):
  * ``process_env_step``: records the (N, G) group rewards and bootstraps each group with its own critic;
  * ``compute_returns``: per-group GAE and the (weighted) sum of the per-group normalised advantages;
  * ``update``: calls ``PPO.update`` unchanged (and reports the KL the whole update moved the policy by,
    ``update_kl``, and each critic's gradient norm before rsl-rl clips all critics together to
    ``max_grad_norm``: ``Critics/grad_norm_<name>``, and that clip's factor ``Critics/clip_coef`` =
    mean over mini-batches of min(1, max_grad_norm / (sqrt(sum_g |grad_g|^2) + 1e-6)): a critic whose loss
    grows, e.g. under a scaled reward group, shrinks every other critic's step); with
    ``clip_critics_separately`` (**extension**) each critic is clipped alone instead (``CriticGradNorms``). Its value term is the mean of the clipped squared error over
    the (B, G) values, i.e. (1/G) sum_g L_g, so the coefficient it uses is ``value_loss_coef * G``, which
    makes the term value_loss_coef * L_V. Each critic's own L_g is recorded for logging by a forward hook
    on the critic during the update (the values of the very forward pass the loss is computed from) and the
    storage's current mini-batch (``MultiCriticRolloutStorage.current_batch``). With ``smoothness_coef``
    lambda > 0 (**extension**, CAPS' temporal term, squared) the loss also gets lambda L_s, the policy mean's
    change between consecutive steps of one episode in the rollout (``temporal_smoothness``), on a random share
    1 / (num_learning_epochs num_mini_batches) of those step pairs per mini-batch (each pair once per update,
    in expectation: a share of 1 / num_mini_batches doubled the update's time); it enters through the same
    critic hook (``AddToBackward``), so rsl-rl's backward pass, gradient clip and step see L + lambda L_s;
  * ``construct_algorithm``: puts the env's reward group names into the config and calls
    ``PPO.construct_algorithm``; ``__init__`` replaces its single-value storage with the multi-critic one.
``tests/multicritic_ppo/test_upstream.py`` fails when one of the upstream methods these rely on changes.
"""

from __future__ import annotations

import contextlib
import difflib

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.env import VecEnv
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict

from .model import MultiCriticModel
from .storage import MultiCriticRolloutStorage


class MultiCriticPPO(PPO):
    critic: MultiCriticModel
    storage: MultiCriticRolloutStorage

    def __init__(self, actor: MLPModel, critic: MultiCriticModel, storage: RolloutStorage,
                 group_names: tuple[str, ...] | list[str] = (), value_loss_coef: float = 1.0,
                 group_weights: dict[str, float] | None = None, clip_critics_separately: bool = False,
                 smoothness_coef: float = 0.0, smoothness_actions: list[int] | None = None,
                 **kwargs) -> None:
        for unsupported in ("rnd_cfg", "symmetry_cfg"):
            if kwargs.get(unsupported):
                raise ValueError(f"MultiCriticPPO does not support '{unsupported}'")
        if kwargs.get("normalize_advantage_per_mini_batch"):
            raise ValueError("MultiCriticPPO normalises each group's advantages over the whole batch; "
                             "set normalize_advantage_per_mini_batch: false")
        if actor.is_recurrent or critic.is_recurrent:
            raise ValueError("MultiCriticPPO supports feed-forward models only")
        self.num_groups = critic.num_critics
        super().__init__(actor, critic, storage, value_loss_coef=value_loss_coef * self.num_groups, **kwargs)
        self.critic_value_loss_coef = value_loss_coef  # the coefficient of L_V = sum_g L_g
        if not isinstance(storage, MultiCriticRolloutStorage):  # built by PPO.construct_algorithm
            storage = MultiCriticRolloutStorage.like(storage, self.num_groups)
        if storage.num_groups != self.num_groups:
            raise ValueError(f"the storage holds {storage.num_groups} groups, the model has {self.num_groups} critics")
        self.storage = storage
        self.transition = MultiCriticRolloutStorage.Transition()
        self.group_names = list(group_names) or [f"group_{g}" for g in range(self.num_groups)]
        if len(self.group_names) != self.num_groups:
            raise ValueError(f"{len(self.group_names)} group names for {self.num_groups} critics")
        self.group_weights = self._weights(group_weights or {})  # (G,)
        self._value_loss_sums: torch.Tensor | None = None  # (G,) while update() runs
        self._critic_grads: CriticGradNorms | None = None  # while update() runs
        self.clip_critics_separately = clip_critics_separately
        if smoothness_coef < 0:
            raise ValueError(f"smoothness_coef must be >= 0, got {smoothness_coef}")
        self.smoothness_coef = smoothness_coef
        self.smoothness_actions = None if smoothness_actions is None else list(smoothness_actions)  # None: all
        self._smoothness: dict | None = None  # while update() runs with smoothness_coef > 0

    def process_env_step(self, obs: TensorDict, rewards: torch.Tensor, dones: torch.Tensor,
                         extras: dict) -> dict[str, torch.Tensor]:
        """Record a step with its group rewards; time-outs bootstrap every critic with its own value. Returns
        the per-env values the rsl-rl logger sums over each episode (total and per-group reward)."""
        if "reward_groups" not in extras:
            raise KeyError("MultiCriticPPO needs extras['reward_groups'] (N, G) from the environment")
        groups = extras["reward_groups"].to(self.device)
        if groups.shape[-1] != self.num_groups:
            raise ValueError(f"the env reports {groups.shape[-1]} reward groups, the model has "
                             f"{self.num_groups} critics")
        step_dict = {"Training/mean_reward": rewards}
        step_dict.update({f"Groups/{name}/episode_reward": groups[:, g] for g, name in enumerate(self.group_names)})
        t = self.transition
        t.group_rewards = groups.clone()
        if "time_outs" in extras:
            # r_t,g += gamma V_g(s_t) where the episode was truncated
            t.group_rewards += self.gamma * t.values * extras["time_outs"].unsqueeze(1).to(self.device)
        t.rewards = t.group_rewards.sum(dim=1)  # the stock buffer keeps the (bootstrapped) total
        t.dones = dones
        self.storage.add_transition(t)
        t.clear()
        self.actor.reset(dones)
        self.critic.reset(dones)
        return step_dict

    def compute_returns(self, obs: TensorDict) -> None:
        """Per-group GAE, per-group normalisation over the batch, (weighted) summed advantage."""
        st = self.storage
        last_values = self.critic(obs).detach()  # (N, G)
        advantage = torch.zeros_like(last_values)
        for step in reversed(range(st.num_transitions_per_env)):
            next_values = last_values if step == st.num_transitions_per_env - 1 else st.values[step + 1]
            not_done = 1.0 - st.dones[step].float()  # (N, 1): an episode boundary cuts every group
            # delta_t,g = r_t,g + gamma (1 - d_t) V_g(s_t+1) - V_g(s_t)
            delta = st.group_rewards[step] + not_done * self.gamma * next_values - st.values[step]
            # A_t,g = delta_t,g + gamma lambda (1 - d_t) A_t+1,g
            advantage = delta + not_done * self.gamma * self.lam * advantage
            st.group_advantages[step] = advantage
        # R_t,g = A_t,g + V_g(s_t)
        st.returns = st.group_advantages + st.values
        flat = st.group_advantages.flatten(0, 1)  # (T N, G)
        normalised = (st.group_advantages - flat.mean(dim=0)) / (flat.std(dim=0) + 1e-8)
        st.advantages = (normalised * self.group_weights).sum(dim=-1, keepdim=True)  # A_t = sum_g w_g A~_t,g

    def _weights(self, by_name: dict[str, float]) -> torch.Tensor:
        """The (G,) advantage weights in group order; a group not named weighs 1, an unknown name is an error."""
        unknown = [n for n in by_name if n not in self.group_names]
        if unknown:
            near = {n: difflib.get_close_matches(n, self.group_names, n=1, cutoff=0.0) for n in unknown}
            raise ValueError("group_weights: unknown reward group(s) " + ", ".join(
                f"'{n}' (did you mean '{near[n][0]}'?)" for n in unknown) + f"; the groups are {self.group_names}")
        return torch.tensor([float(by_name.get(n, 1.0)) for n in self.group_names], device=self.device)

    def update(self) -> tuple[dict[str, float], dict[str, float]]:
        """rsl-rl's PPO update; the losses add each critic's value loss and report L_V = sum_g L_g, the stats
        add each group's mean step reward, return and advantage spread over the rollout."""
        stats = self.group_stats()  # before PPO.update clears the storage
        self._value_loss_sums = torch.zeros(self.num_groups)
        with contextlib.ExitStack() as hooks:  # every hook is off again when the update ends, however it ends
            hooks.enter_context(self._raw_critic.register_forward_hook(self._record_value_losses))
            self._critic_grads = hooks.enter_context(CriticGradNorms(
                self._raw_critic, self.optimizer, self.max_grad_norm, self.clip_critics_separately))
            if self.smoothness_coef > 0:
                st = self.storage
                pairs = temporal_pairs(st.dones)
                per_step = -(-len(pairs) // (self.num_learning_epochs * self.num_mini_batches))  # ceil
                self._smoothness = {"obs": st.observations.flatten(0, 1), "pairs": pairs, "size": per_step,
                                    "sum": 0.0}
                hooks.enter_context(self._raw_critic.register_forward_hook(self._add_smoothness_loss))
            try:
                losses, upstream_stats = super().update()
                num_updates = self.num_learning_epochs * self.num_mini_batches
                per_critic = self._value_loss_sums / num_updates
                if self._smoothness is not None:
                    losses["smoothness"] = self._smoothness["sum"] / num_updates
            finally:
                grads, self._critic_grads = self._critic_grads, None
                self._value_loss_sums = self._smoothness = None
                self.storage.current_batch = None
        losses["value"] = float(per_critic.sum())
        losses.update({f"value_{name}": float(per_critic[g]) for g, name in enumerate(self.group_names)})
        return losses, {**upstream_stats, **stats, **grads.stats(self.group_names), "Policy/update_kl": self.update_kl()}

    def reduce_parameters(self) -> None:
        """rsl-rl's all-reduce of the gradients (torchrun), between backward and the clip; the critics' gradient
        norms are then read again from the averaged gradients the clip receives."""
        super().reduce_parameters()
        if self._critic_grads is not None:
            self._critic_grads.recount()

    @torch.no_grad()
    def update_kl(self) -> float:
        """The policy's change over one iteration: mean over the stored rollout of KL(pi_old(.|o) || pi_new(.|o)),
        pi_old the policy that collected it, pi_new the updated one (its observation normaliser included). The
        adaptive learning rate holds the KL of each mini-batch step near ``desired_kl`` but never goes below
        rsl-rl's floor of 1e-5; this reports what an iteration's update actually moved."""
        st = self.storage
        old = tuple(p.flatten(0, 1) for p in st.distribution_params)
        self.actor(st.observations.flatten(0, 1), stochastic_output=True)  # sets the distribution's params
        return self.actor.get_kl_divergence(old, self.actor.output_distribution_params).mean().item()

    def group_stats(self) -> dict[str, float]:
        """Mean step reward, return and advantage std of every reward group over the stored rollout."""
        st = self.storage
        rewards, returns = st.group_rewards.mean(dim=(0, 1)), st.returns.mean(dim=(0, 1))
        adv_std = st.group_advantages.flatten(0, 1).std(dim=0)
        stats = {}
        for g, name in enumerate(self.group_names):
            stats[f"Groups/{name}/step_reward"] = rewards[g].item()
            stats[f"Groups/{name}/return"] = returns[g].item()
            stats[f"Groups/{name}/advantage_std"] = adv_std[g].item()
        return stats

    def value_losses(self, values: torch.Tensor, old_values: torch.Tensor, returns: torch.Tensor) -> torch.Tensor:
        """Each critic's value loss over a mini-batch, (G,): PPO.update's formula without the mean over G."""
        if self.use_clipped_value_loss:
            clipped = old_values + (values - old_values).clamp(-self.clip_param, self.clip_param)
            per_sample = torch.max((values - returns).pow(2), (clipped - returns).pow(2))
        else:
            per_sample = (returns - values).pow(2)
        return per_sample.mean(dim=0)

    def _record_value_losses(self, module, args, values: torch.Tensor) -> None:
        """Forward hook of the critic, registered by ``update`` for its duration: for a forward pass with
        gradients on a mini-batch (the one the loss is computed from), add each critic's loss on it to the
        running sums."""
        batch = self.storage.current_batch
        if self._value_loss_sums is None or batch is None or not torch.is_grad_enabled():
            return
        with torch.no_grad():
            self._value_loss_sums += self.value_losses(values.float(), batch.values, batch.returns).cpu()

    def _add_smoothness_loss(self, module, args, values: torch.Tensor) -> torch.Tensor | None:
        """Forward hook of the critic while ``update`` runs with smoothness: for the forward pass with gradients
        on a mini-batch, the values unchanged, carrying lambda L_s on a random 1 / (epochs x mini-batches) of the
        rollout's consecutive step pairs into the backward pass of the loss they feed."""
        sm = self._smoothness
        if sm is None or self.storage.current_batch is None or not torch.is_grad_enabled() or not len(sm["pairs"]):
            return None
        pairs = sm["pairs"]
        chosen = pairs[torch.randperm(len(pairs), device=pairs.device)[:sm["size"]]]
        loss = temporal_smoothness(self.actor, sm["obs"], chosen, self.storage.num_envs, self.smoothness_actions)
        sm["sum"] += loss.item()
        return AddToBackward.apply(values, self.smoothness_coef * loss)

    @staticmethod
    def construct_algorithm(obs: TensorDict, env: VecEnv, cfg: dict, device: str) -> "MultiCriticPPO":
        """``PPO.construct_algorithm`` with G critics, G = the env's reward groups (``reward_group_names``)."""
        names = list(getattr(env, "reward_group_names", [])) or list(cfg["algorithm"].get("group_names", []))
        if not names:
            raise ValueError("MultiCriticPPO needs the env's reward_group_names (or algorithm.group_names)")
        cfg["algorithm"] = {**cfg["algorithm"], "group_names": names}
        joints = cfg["algorithm"].pop("smoothness_joints", None)
        if joints is not None:  # a joint selection by name -> the indices of those joints' actions
            if not hasattr(env, "action_indices"):
                raise ValueError("algorithm.smoothness_joints needs an env that names its actions (action_indices)")
            cfg["algorithm"]["smoothness_actions"] = env.action_indices(joints)
        cfg["critic"] = {**cfg["critic"], "num_critics": len(names)}
        return PPO.construct_algorithm(obs, env, cfg, device)


def temporal_pairs(dones: torch.Tensor) -> torch.Tensor:
    """The step pairs (t, t+1) of one episode in a (T, N, 1) rollout, as flat indices i = t N + n of step t (its
    successor is i + N): every t < T - 1 whose step did not end the episode (o_t+1 is then its next observation,
    not a reset's)."""
    t_max, n = dones.shape[:2]
    keep = dones[:-1].view(t_max - 1, n) == 0
    return torch.nonzero(keep.flatten(), as_tuple=True)[0]


def temporal_smoothness(actor: MLPModel, observations: TensorDict, pairs: torch.Tensor, num_envs: int,
                        actions: list[int] | None = None) -> torch.Tensor:
    """CAPS' temporal term, squared (CAPS: the distance), on the policy mean mu (the deterministic action), over
    flat rollout indices ``pairs`` (``temporal_pairs``) of the flattened (T N) observations:
        L_s = mean_pairs sum_{j in actions} (mu_j(o_t) - mu_j(o_t+1))^2       (all actions if None)
    One forward pass of both halves; the actor's distribution is left as it was."""
    both = torch.cat([observations[pairs], observations[pairs + num_envs]])
    mean = actor(both)
    if actions is not None:
        mean = mean[:, actions]
    now, after = mean.float().chunk(2)
    return (now - after).pow(2).sum(dim=-1).mean()


class AddToBackward(torch.autograd.Function):
    """y = x in the forward pass; in the backward pass x gets y's gradient and the scalar ``extra`` the gradient
    1: any loss L computed from y is differentiated as L + extra (once per backward pass, however often y is
    used), and the gradient of ``extra`` reaches whatever parameters it depends on."""

    @staticmethod
    def forward(ctx, x: torch.Tensor, extra: torch.Tensor) -> torch.Tensor:
        ctx.extra_dtype = extra.dtype
        return x.clone()

    @staticmethod
    def backward(ctx, grad: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return grad, torch.ones((), dtype=ctx.extra_dtype, device=grad.device)


class CriticGradNorms:
    """Each critic's gradient norm |grad_g| per optimizer step, read before rsl-rl's clip: every critic
    parameter's post-accumulate-grad hook adds its squared gradient (its critic's slice of a batched tensor) to
    the step's (G,) sums as backward produces it; under torchrun ``recount`` reads them again after the
    all-reduce; the optimizer's step pre-hook, which runs after the clip, closes the step. With ``separately``
    that hook also turns rsl-rl's joint clip into one per critic: critic g's gradient, already scaled by the
    joint c = min(1, m / (sqrt(sum_g n_g^2) + 1e-6)), is rescaled by min(1, m / (n_g + 1e-6)) / c (n_g its norm
    before the clip, m = max_grad_norm; torch's formula per critic). A context manager: its hooks are removed
    on exit."""

    def __init__(self, critic: MultiCriticModel, optimizer: torch.optim.Optimizer, max_grad_norm: float | None,
                 separately: bool = False):
        self.max_grad_norm, self.separately = max_grad_norm, separately and max_grad_norm is not None
        self.num, self.device = critic.num_critics, next(critic.parameters()).device
        self.params = [(g, param, index) for g in range(self.num) for param, index in critic.critic_parameters(g)]
        self.sums = torch.zeros(self.num, device=self.device)  # this step's sum_params |grad|^2 per critic
        self.norms: list[torch.Tensor] = []  # (G,) per finished step
        self.handles = [optimizer.register_step_pre_hook(self._close_step)]
        for g, param, index in self.params:
            self.handles.append(param.register_post_accumulate_grad_hook(self._adder(g, index)))

    @staticmethod
    def _squared(param: torch.Tensor, index: int | None) -> torch.Tensor:
        grad = param.grad if index is None else param.grad[index]
        return grad.detach().float().pow(2).sum()

    def _adder(self, g: int, index: int | None):
        def add(param: torch.Tensor) -> None:
            self.sums[g] += self._squared(param, index)
        return add

    def recount(self) -> None:
        """The step's sums from the gradients as they are now (after an all-reduce)."""
        self.sums = torch.zeros(self.num, device=self.device)
        for g, param, index in self.params:
            if param.grad is not None:
                self.sums[g] += self._squared(param, index)

    def _close_step(self, optimizer, args, kwargs) -> None:
        norms = self.sums.sqrt()
        self.norms.append(norms)
        self.sums = torch.zeros(self.num, device=self.device)
        if self.separately:
            m = self.max_grad_norm
            joint = (m / (norms.pow(2).sum().sqrt() + 1e-6)).clamp(max=1.0)
            rescale = (m / (norms + 1e-6)).clamp(max=1.0) / joint  # (G,)
            with torch.no_grad():
                for g, param, index in self.params:
                    if param.grad is not None:
                        (param.grad if index is None else param.grad[index]).mul_(rescale[g])

    def __enter__(self) -> "CriticGradNorms":
        return self

    def __exit__(self, *exc) -> None:
        for handle in self.handles:
            handle.remove()

    def stats(self, names: list[str]) -> dict[str, float]:
        """Means over the update's steps: ``Critics/grad_norm_<name>`` and ``Critics/clip_coef``."""
        if not self.norms:
            return {}
        norms = torch.stack(self.norms).cpu()  # (steps, G)
        out = {f"Critics/grad_norm_{name}": float(norms[:, g].mean()) for g, name in enumerate(names)}
        if self.max_grad_norm is not None:
            total = norms.pow(2).sum(dim=1).sqrt()
            out["Critics/clip_coef"] = float((self.max_grad_norm / (total + 1e-6)).clamp(max=1.0).mean())
        return out
