"""The array operations of the shared evaluation code (``deploy.arrays``) in torch, on the env's device: the
env rollout's commander and metrics compute in the env's float32 tensors."""

from __future__ import annotations

import numpy as np
import torch

from .. import lie
from ..mdp.commands.ee_trajectory import reference_orientation


class TorchOps:
    """torch, float32, on ``device``: the env rollout's arithmetic (``deploy.arrays`` lists the names)."""

    lie = lie
    stack = staticmethod(torch.stack)
    concat = staticmethod(torch.cat)
    clip = staticmethod(torch.clamp)
    clamp_min = staticmethod(torch.clamp_min)
    sqrt = staticmethod(torch.sqrt)
    where = staticmethod(torch.where)
    zeros_like = staticmethod(torch.zeros_like)
    reference_orientation = staticmethod(reference_orientation)  # the training commands' own

    def __init__(self, device: torch.device | str = "cpu"):
        self.device = device

    def asarray(self, x) -> torch.Tensor:
        return torch.as_tensor(x, dtype=torch.float32, device=self.device)

    @staticmethod
    def copy(x: torch.Tensor) -> torch.Tensor:
        return x.clone()

    def index(self, ids) -> torch.Tensor:
        return torch.tensor(ids, dtype=torch.long, device=self.device)

    def zeros(self, shape, boolean: bool = False) -> torch.Tensor:
        return torch.zeros(shape, dtype=torch.bool if boolean else torch.float32, device=self.device)

    @staticmethod
    def to_numpy(x: torch.Tensor) -> np.ndarray:
        return x.cpu().numpy().astype(np.float64)

    @staticmethod
    def norm(x: torch.Tensor) -> torch.Tensor:
        return x.norm(dim=-1)

    @staticmethod
    def amax(x: torch.Tensor) -> torch.Tensor:
        return x.max(dim=0).values

    @staticmethod
    def nonzero(mask: torch.Tensor) -> torch.Tensor:
        return mask.nonzero().squeeze(-1)
