"""Small synthetic rollouts for the algorithm tests (no simulator); importable as `ppo_fixtures`."""

import pytest
import torch
from rsl_rl.models import MLPModel
from tensordict import TensorDict

from multicritic_ppo import MultiCriticModel, MultiCriticPPO, MultiCriticRolloutStorage

N, T, OBS, ACT, G = 6, 5, 7, 3, 3
GAUSS = {"class_name": "GaussianDistribution", "init_std": 1.0, "std_type": "scalar"}
GROUPS = {"actor": ["policy"], "critic": ["policy"]}


def zero_last_layer(policy: torch.nn.Module) -> None:
    """Zero the weights and bias of the policy's last Linear layer: its mean action is then exactly 0."""
    last = [m for m in policy.modules() if isinstance(m, torch.nn.Linear)][-1]
    torch.nn.init.zeros_(last.weight)
    torch.nn.init.zeros_(last.bias)


def obs_batch(n=N, seed=0):
    g = torch.Generator().manual_seed(seed)
    return TensorDict({"policy": torch.randn(n, OBS, generator=g)}, batch_size=[n])


def make_mc(num_groups=G, batched=False, **alg):
    torch.manual_seed(0)
    obs = obs_batch()
    actor = MLPModel(obs, GROUPS, "actor", ACT, [16, 16], "elu", True, distribution_cfg=GAUSS)
    critic = MultiCriticModel(obs, GROUPS, "critic", 1, [16, 16], "elu", True, num_critics=num_groups,
                              batched=batched)
    storage = MultiCriticRolloutStorage(N, T, obs, [ACT], num_groups)
    alg = {"num_learning_epochs": 2, "num_mini_batches": 2, **alg}
    return MultiCriticPPO(actor, critic, storage, group_names=[f"g{i}" for i in range(num_groups)], **alg)


@pytest.fixture
def synthetic():
    """Rewards (T, N, G), dones (T, N), time-outs (T, N) and observations for T steps."""
    g = torch.Generator().manual_seed(3)
    rewards = torch.randn(T, N, G, generator=g)
    dones = torch.zeros(T, N, dtype=torch.bool)
    dones[1, 0] = dones[3, 2] = dones[2, 4] = True
    time_outs = torch.zeros(T, N, dtype=torch.bool)
    time_outs[3, 2] = True  # env 2's episode at step 3 is a truncation
    obs = [obs_batch(seed=10 + t) for t in range(T + 1)]
    return rewards, dones, time_outs, obs


def fill(alg, synthetic, groups=None):
    rewards, dones, time_outs, obs = synthetic
    for t in range(T):
        alg.act(obs[t])
        r = rewards[t] if groups is None else rewards[t, :, :groups]
        alg.process_env_step(obs[t + 1], r.sum(dim=1), dones[t],
                             {"reward_groups": r, "time_outs": time_outs[t].float()})
    return obs[T]
