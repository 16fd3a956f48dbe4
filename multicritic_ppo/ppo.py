"""Multi-critic PPO (SPEC 5, paper sec. 3.4) as a subclass of rsl-rl's ``PPO``.

Rewards come in G groups (the env's ``extras["reward_groups"]``, (N, G)); critic g estimates V_g. Per
group g, with d_t = 1 if the episode ended at t:
    time-out bootstrap   r_t,g <- r_t,g + gamma V_g(s_t)                  (only where the episode timed out)
    TD error             delta_t,g = r_t,g + gamma (1 - d_t) V_g(s_t+1) - V_g(s_t)
    GAE                  A_t,g = delta_t,g + gamma lambda (1 - d_t) A_t+1,g
    return (target)      R_t,g = A_t,g + V_g(s_t)
    normalisation        A~_t,g = (A_t,g - mean(A_g)) / (std(A_g) + 1e-8)    over the whole batch
    total advantage      A_t = sum_g A~_t,g                                  (no weights)
Policy loss: the clipped surrogate on A_t. Value loss: the SUM over critics of each critic's clipped value
loss, L_V = sum_g mean_b max((V_g - R_g)^2, (V_g,old + clip(V_g - V_g,old, +-eps) - R_g)^2).
Loss = L_surrogate + value_loss_coef * L_V - entropy_coef * entropy. With one group this is exactly
rsl-rl's PPO (tests/multicritic_ppo/test_ppo.py checks the losses are identical).
"""

from __future__ import annotations

import torch
import torch.nn as nn
from rsl_rl.algorithms import PPO
from rsl_rl.env import VecEnv
from rsl_rl.models import MLPModel
from rsl_rl.utils import resolve_class, resolve_obs_groups
from tensordict import TensorDict

from .model import MultiCriticModel
from .storage import MultiCriticRolloutStorage


class MultiCriticPPO(PPO):
    critic: MultiCriticModel

    def __init__(self, actor: MLPModel, critic: MultiCriticModel, storage: MultiCriticRolloutStorage,
                 group_names: tuple[str, ...] | list[str] = (), **kwargs) -> None:
        for unsupported in ("rnd_cfg", "symmetry_cfg"):
            if kwargs.get(unsupported):
                raise ValueError(f"MultiCriticPPO does not support '{unsupported}'")
        if kwargs.get("normalize_advantage_per_mini_batch"):
            raise ValueError("MultiCriticPPO normalises each group's advantages over the whole batch; "
                             "set normalize_advantage_per_mini_batch: false")
        if actor.is_recurrent or critic.is_recurrent:
            raise ValueError("MultiCriticPPO supports feed-forward models only")
        super().__init__(actor, critic, storage, **kwargs)
        self.transition = MultiCriticRolloutStorage.Transition()
        self.num_groups = critic.num_critics
        self.group_names = list(group_names) or [f"group_{g}" for g in range(self.num_groups)]
        if len(self.group_names) != self.num_groups:
            raise ValueError(f"{len(self.group_names)} group names for {self.num_groups} critics")

    def process_env_step(self, obs: TensorDict, rewards: torch.Tensor, dones: torch.Tensor, extras: dict) -> None:
        """Record a step with its group rewards; time-outs bootstrap every critic with its own value."""
        if "reward_groups" not in extras:
            raise KeyError("MultiCriticPPO needs extras['reward_groups'] (N, G) from the environment")
        t = self.transition
        t.group_rewards = extras["reward_groups"].to(self.device).clone()
        if t.group_rewards.shape[-1] != self.num_groups:
            raise ValueError(f"the env reports {t.group_rewards.shape[-1]} reward groups, the model has "
                             f"{self.num_groups} critics")
        if "time_outs" in extras:
            # r_t,g += gamma V_g(s_t) where the episode was truncated
            t.group_rewards += self.gamma * t.values * extras["time_outs"].unsqueeze(1).to(self.device)
        t.rewards = t.group_rewards.sum(dim=1)  # the stock buffer keeps the (bootstrapped) total
        t.dones = dones
        self.storage.add_transition(t)
        t.clear()
        self.actor.reset(dones)
        self.critic.reset(dones)

    def compute_returns(self, obs: TensorDict) -> None:
        """Per-group GAE, per-group normalisation over the batch, summed advantage."""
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
        st.advantages = normalised.sum(dim=-1, keepdim=True)  # A_t = sum_g A~_t,g

    def update(self) -> dict[str, float]:
        """PPO epochs over mini-batches: clipped surrogate on A, summed per-critic clipped value losses."""
        sums = {"surrogate": 0.0, "entropy": 0.0, "value": 0.0}
        value_sums = torch.zeros(self.num_groups)
        batches = self.storage.mini_batch_generator(self.num_mini_batches, self.num_learning_epochs)
        for batch in batches:
            with torch.amp.autocast(device_type=torch.device(self.device).type, enabled=self.use_mixed_precision,
                                    dtype=torch.bfloat16):
                self.actor(batch.observations, stochastic_output=True)
                log_prob = self.actor.get_output_log_prob(batch.actions)
                values = self.critic(batch.observations)  # (B, G)
                entropy = self.actor.output_entropy
                self._adapt_learning_rate(batch.old_distribution_params, self.actor.output_distribution_params)
                surrogate = self._surrogate_loss(log_prob, batch.old_actions_log_prob, batch.advantages)
                per_critic = self._value_losses(values, batch.values, batch.returns)  # (G,)
                value_loss = per_critic.sum()
                loss = surrogate + self.value_loss_coef * value_loss - self.entropy_coef * entropy.mean()
            self.optimizer.zero_grad()
            loss.backward()
            if self.is_multi_gpu:
                self.reduce_parameters()
            nn.utils.clip_grad_norm_(self.actor.parameters(), self.max_grad_norm)
            nn.utils.clip_grad_norm_(self.critic.parameters(), self.max_grad_norm)
            self.optimizer.step()
            sums["surrogate"] += surrogate.item()
            sums["entropy"] += entropy.mean().item()
            sums["value"] += value_loss.item()
            value_sums += per_critic.detach().float().cpu()
        obs = self.storage.observations.flatten(0, 1)
        self.actor.update_normalization(obs)
        self.critic.update_normalization(obs)
        n = self.num_learning_epochs * self.num_mini_batches
        losses = {k: v / n for k, v in sums.items()}
        losses.update({f"value_{name}": float(value_sums[g]) / n for g, name in enumerate(self.group_names)})
        self.storage.clear()
        return losses

    def _surrogate_loss(self, log_prob, old_log_prob, advantages) -> torch.Tensor:
        """E[max(-A r, -A clip(r, 1 +- eps))], r = pi / pi_old."""
        ratio = torch.exp(log_prob - torch.squeeze(old_log_prob))
        adv = torch.squeeze(advantages)
        clipped = torch.clamp(ratio, 1.0 - self.clip_param, 1.0 + self.clip_param)
        return torch.max(-adv * ratio, -adv * clipped).mean()

    def _value_losses(self, values, old_values, returns) -> torch.Tensor:
        """Each critic's (clipped) value loss, (G,)."""
        if self.use_clipped_value_loss:
            clipped = old_values + (values - old_values).clamp(-self.clip_param, self.clip_param)
            per_sample = torch.max((values - returns).pow(2), (clipped - returns).pow(2))
        else:
            per_sample = (returns - values).pow(2)
        return per_sample.mean(dim=0)

    def _adapt_learning_rate(self, old_params, new_params) -> None:
        """rsl-rl's adaptive schedule: lr / 1.5 if KL > 2 kl*, lr * 1.5 if KL < kl* / 2 (rank 0 decides)."""
        if self.desired_kl is None or self.schedule != "adaptive":
            return
        with torch.inference_mode():
            kl = self.actor.get_kl_divergence(old_params, new_params).mean()
            if self.is_multi_gpu:
                torch.distributed.all_reduce(kl, op=torch.distributed.ReduceOp.SUM)
                kl /= self.gpu_world_size
            if self.gpu_global_rank == 0:
                if kl > self.desired_kl * 2.0:
                    self.learning_rate = max(1e-5, self.learning_rate / 1.5)
                elif self.desired_kl / 2.0 > kl > 0.0:
                    self.learning_rate = min(1e-2, self.learning_rate * 1.5)
            if self.is_multi_gpu:
                lr = torch.tensor(self.learning_rate, device=self.device)
                torch.distributed.broadcast(lr, src=0)
                self.learning_rate = lr.item()
            for group in self.optimizer.param_groups:
                group["lr"] = self.learning_rate

    @staticmethod
    def construct_algorithm(obs: TensorDict, env: VecEnv, cfg: dict, device: str) -> "MultiCriticPPO":
        """Like ``PPO.construct_algorithm``, with G critics (G = the env's reward groups) and their storage."""
        alg_class, alg_cfg = resolve_class(cfg["algorithm"])
        actor_class, actor_cfg = resolve_class(cfg["actor"])
        critic_class, critic_cfg = resolve_class(cfg["critic"])
        cfg["obs_groups"] = resolve_obs_groups(obs, cfg["obs_groups"], ["actor", "critic"])
        names = list(getattr(env, "reward_group_names", [])) or [f"group_{g}" for g in range(critic_cfg.get(
            "num_critics", 1))]
        critic_cfg["num_critics"] = len(names)
        actor = actor_class(obs, cfg["obs_groups"], "actor", env.num_actions, **actor_cfg).to(device)
        critic = critic_class(obs, cfg["obs_groups"], "critic", 1, **critic_cfg).to(device)
        storage = MultiCriticRolloutStorage(env.num_envs, cfg["num_steps_per_env"], obs, [env.num_actions],
                                            len(names), device)
        alg = alg_class(actor, critic, storage, group_names=names, device=device, **alg_cfg,
                        multi_gpu_cfg=cfg["multi_gpu"])
        alg.compile(cfg.get("torch_compile_mode"))
        return alg
