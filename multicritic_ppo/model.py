"""The multi-critic model: one value MLP per reward group (docs/design.md, "Multi-critic PPO").

``MultiCriticModel`` is an rsl-rl ``MLPModel`` (same observation groups, the same running observation
normaliser) whose head is G separate MLPs; ``forward`` returns the values (N, G), column g estimating the
return of reward group g. Two layouts of the same function:
  * ``ModuleList`` (default): critic g is ``critics.<g>``, a plain ``rsl_rl.modules.MLP``;
  * ``batched``: the G critics' layer weights are stacked, W_l of shape (G, in, out), and evaluated with one
    batched matmul per layer, x_{l+1} = act(x_l W_l + b_l) for all critics at once. Each critic still has
    its own parameters (slice g of every stacked tensor); checkpoint keys are ``critics.weights.<l>``
    (G, in, out) and ``critics.biases.<l>`` (G, 1, out).
Both layouts initialise each critic like ``rsl_rl.modules.MLP`` (PyTorch's default Linear init).

The design's ``MultiCriticActorCritic`` is, in rsl-rl 5/6 terms, two models: the actor, a stock
``MLPModel`` with a Gaussian output distribution, and this critic model; ``MultiCriticPPO`` holds both.
"""

from __future__ import annotations

import math

import torch
import torch.nn as nn
from rsl_rl.models import MLPModel
from rsl_rl.modules import MLP
from rsl_rl.utils import resolve_nn_activation
from tensordict import TensorDict


class BatchedMLP(nn.Module):
    """G independent MLPs with identical shapes, evaluated together with batched matmuls."""

    def __init__(self, num: int, input_dim: int, output_dim: int, hidden_dims, activation: str = "elu"):
        super().__init__()
        dims = [input_dim, *hidden_dims, output_dim]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(dims[:-1], dims[1:]):
            bound = 1.0 / math.sqrt(fan_in)  # nn.Linear's default: kaiming_uniform(a=sqrt 5) -> U(+-1/sqrt(fan_in))
            self.weights.append(nn.Parameter(torch.empty(num, fan_in, fan_out).uniform_(-bound, bound)))
            self.biases.append(nn.Parameter(torch.empty(num, 1, fan_out).uniform_(-bound, bound)))
        self.activation = resolve_nn_activation(activation)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(N, in) -> (N, G, out)."""
        h = x.unsqueeze(0).expand(self.weights[0].shape[0], *x.shape)  # (G, N, in)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            h = torch.baddbmm(b, h, w)  # b + h @ w, per critic
            if i < last:
                h = self.activation(h)
        return h.transpose(0, 1)


class MultiCriticModel(MLPModel):
    """G value functions on the same observations: (N, obs) -> (N, G)."""

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        hidden_dims: tuple[int, ...] | list[int] = (512, 256, 128),
        activation: str = "elu",
        obs_normalization: bool = False,
        num_critics: int = 3,
        batched: bool = False,
    ) -> None:
        if output_dim != 1:
            raise ValueError(f"each critic outputs one value (output_dim=1), got {output_dim}")
        super().__init__(obs, obs_groups, obs_set, 1, hidden_dims=hidden_dims, activation=activation,
                         obs_normalization=obs_normalization, network_cfg=None, distribution_cfg=None)
        del self.mlp  # the single head of MLPModel is replaced by G critics
        self.num_critics, self.batched = num_critics, batched
        latent = self._get_latent_dim()
        if batched:
            self.critics = BatchedMLP(num_critics, latent, 1, hidden_dims, activation)
        else:
            self.critics = nn.ModuleList(MLP(latent, 1, hidden_dims, activation) for _ in range(num_critics))

    def forward(self, obs: TensorDict, masks=None, hidden_state=None, stochastic_output: bool = False) -> torch.Tensor:
        latent = self.get_latent(obs, masks, hidden_state)
        if self.batched:
            return self.critics(latent).squeeze(-1)
        return torch.cat([critic(latent) for critic in self.critics], dim=-1)

    def critic_parameters(self, g: int) -> list[tuple[nn.Parameter, int | None]]:
        """Critic g's parameters as (parameter, index): in the batched layout each stacked tensor with g (its
        slice), else critic g's own tensors with None (the whole tensor)."""
        if self.batched:
            return [(p, g) for p in (*self.critics.weights, *self.critics.biases)]
        return [(p, None) for p in self.critics[g].parameters()]
