"""Multi-critic PPO on rsl-rl: model, storage, algorithm, runner, export, training config
(docs/design.md, "Multi-critic PPO")."""

from .model import BatchedMLP, MultiCriticModel
from .ppo import MultiCriticPPO
from .runner import (CheckpointMismatch, DeviceUnavailable, Runner, check_device, completed_iterations,
                     curriculum_iteration)
from .storage import MultiCriticRolloutStorage
from .train_cfg import AlgorithmCfg, DistillationCfg, ModelCfg, TrainCfg, to_rsl_rl, to_rsl_rl_distillation

__all__ = ["AlgorithmCfg", "BatchedMLP", "CheckpointMismatch", "DeviceUnavailable", "DistillationCfg", "ModelCfg", "MultiCriticModel",
           "MultiCriticPPO", "MultiCriticRolloutStorage", "Runner", "TrainCfg", "to_rsl_rl",
           "check_device", "completed_iterations", "curriculum_iteration", "to_rsl_rl_distillation"]
