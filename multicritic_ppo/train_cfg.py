"""Typed configuration of training: the ``train`` section of a task file.

Defaults are the paper's teacher hyperparameters (table 7) and student distillation (table 8).
``to_rsl_rl`` turns it into the nested ``class_name`` dict rsl-rl's runners expect (a fresh dict each call:
rsl-rl's constructors pop keys out of the dicts they are given).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal


@dataclass(frozen=True)
class ModelCfg:
    hidden_dims: tuple[int, ...] = (512, 256, 128)
    activation: str = "elu"  # the paper says ReLU in one place and ELU in another [decision: ELU]
    obs_normalization: bool = True  # rsl-rl's running normaliser (EmpiricalNormalization)


@dataclass(frozen=True)
class AlgorithmCfg:
    multi_critic: bool = True  # false: the single-critic ablation, rsl-rl's stock PPO on the summed reward
    batched_critics: bool = False  # evaluate the G critics with batched matmuls (same function, one kernel)
    learning_rate: float = 3.0e-4
    schedule: Literal["adaptive", "fixed"] = "adaptive"
    desired_kl: float = 0.01
    entropy_coef: float = 0.002
    value_loss_coef: float = 1.0
    clip_param: float = 0.2
    use_clipped_value_loss: bool = True
    num_learning_epochs: int = 8
    num_mini_batches: int = 4
    gamma: float = 0.99
    lam: float = 0.95
    max_grad_norm: float = 1.0
    # rsl-rl clips the actor's gradient to max_grad_norm, and all critics' gradients together; true: each
    # critic's alone (a critic whose loss grows, e.g. under a scaled reward group, then no longer shrinks the
    # others' steps)
    clip_critics_separately: bool = False
    # initial std of the Gaussian policy: one value, or one per action in the env's action order (arm joints, then
    # legs); the exploration noise in joint space is this times the action scale of each joint
    init_noise_std: float | tuple[float, ...] = 1.0
    # weight w_g of each reward group's normalised advantage in the surrogate's, A = sum_g w_g A~_g, by group
    # name (a group left out weighs 1). Empty: the paper's plain sum (sec. 3.4 avoids weights on purpose); a
    # weight below 1 keeps a group whose raw advantages barely spread from being amplified to unit variance
    group_weights: dict[str, float] = field(default_factory=dict)
    # lambda of a temporal smoothness loss on the policy mean (CAPS' temporal term, squared; 0: off), added to the
    # PPO loss:
    #   lambda mean_{(t, t+1) of one episode} sum_{j in smoothness_joints} (mu_j(o_t) - mu_j(o_t+1))^2
    # (mu in action units); a policy whose deterministic actions chatter pays for it, its exploration noise does not
    smoothness_coef: float = 0.0
    smoothness_joints: str | tuple[str, ...] | None = None  # "arm", "legs", joint-name regexes; None: every action

    def __post_init__(self) -> None:
        if not all(w >= 0 for w in self.group_weights.values()):
            raise ValueError(f"train.algorithm.group_weights must be >= 0, got {dict(self.group_weights)}")
        if self.group_weights and not self.multi_critic:
            raise ValueError("train.algorithm.group_weights weighs the critics' advantages: it needs multi_critic")
        if self.clip_critics_separately and not self.multi_critic:
            raise ValueError("train.algorithm.clip_critics_separately clips each critic: it needs multi_critic")
        if self.smoothness_coef < 0:
            raise ValueError(f"train.algorithm.smoothness_coef must be >= 0, got {self.smoothness_coef}")
        if self.smoothness_coef > 0 and not self.multi_critic:
            raise ValueError("train.algorithm.smoothness_coef is an extension of MultiCriticPPO: it needs multi_critic")
        stds = self.init_noise_std if isinstance(self.init_noise_std, tuple) else (self.init_noise_std,)
        if not stds or not all(x > 0 for x in stds):
            raise ValueError(f"train.algorithm.init_noise_std must be > 0 (one value or one per action), got "
                             f"{self.init_noise_std}")


@dataclass(frozen=True)
class DistillationCfg:
    """Teacher-student distillation (rsl-rl ``Distillation``): the student sees ``policy`` with noise."""

    learning_rate: float = 1.0e-3
    num_learning_epochs: int = 8
    gradient_length: int = 16  # steps per gradient step: a divisor of epochs x steps (8 x 24 = 192); rsl-rl
    # never backpropagates the remainder (its default 15 left 12 of the 192 steps out)
    loss_type: Literal["mse", "huber"] = "mse"
    max_grad_norm: float | None = None
    student_obs: tuple[str, ...] = ("policy",)
    teacher_obs: tuple[str, ...] = ("policy_clean", "privileged")
    init_noise_std: float | tuple[float, ...] = 0.1  # the student's action noise while it collects (one value or
    # one per action); fixed: the behaviour-cloning loss trains the mean only
    # one weight per action of the behaviour loss, None: rsl-rl's unweighted mean. Weighted:
    #   L = mean_{samples, i}(w_i l(a_i, a*_i)) / mean_i(w_i)        (l: loss_type elementwise)
    # so uniform weights give rsl-rl's loss. w_i = s_i^2 (s_i the action's joint scale) makes it the loss of the
    # joint targets in rad^2, not of the normalised actions
    loss_weights: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.loss_weights is not None and not all(w > 0 for w in self.loss_weights):
            raise ValueError(f"train.distillation.loss_weights must be > 0 (one per action), got {self.loss_weights}")


@dataclass(frozen=True)
class TrainCfg:
    num_steps_per_env: int = 24
    max_iterations: int = 50000
    save_interval: int = 100  # [iterations] between checkpoints (the last one is always saved)
    # [min] stop after the iteration at which the run's training wall time reaches this (every sitting counts:
    # checkpoints carry it as ``wall_s``), whichever of it and max_iterations comes first; None: no limit.
    # Comparisons at equal wall time (e.g. single vs multi critic) set it.
    max_minutes: float | None = None
    seed: int = 0
    device: str = "cpu"
    torch_threads: int = 0  # torch threads of the PPO update; 0: every CPU of this process
    collect_torch_threads: int = 1  # torch threads while collecting: the env's small tensors run fastest on
    # one thread, and idle OpenMP workers would spin against MuJoCo's stepping threads
    actor: ModelCfg = ModelCfg()
    critic: ModelCfg = ModelCfg()
    algorithm: AlgorithmCfg = AlgorithmCfg()
    distillation: DistillationCfg = DistillationCfg()
    obs_groups: dict[str, tuple[str, ...]] = field(
        default_factory=lambda: {"actor": ("policy", "privileged"), "critic": ("policy", "privileged")})
    logger: Literal["tensorboard"] = "tensorboard"
    init_checkpoint: str | None = None  # warm start (``train.py --init``): the actor and critics, with their
    # normalisers, of this checkpoint -- of any task with the same observations, actions, networks and reward
    # groups (a staged curriculum); the optimizer, the iteration count and the run folder start fresh; a resumed
    # run ignores it (its own checkpoint has everything)
    init_action_std: float | None = None  # with init_checkpoint: the policy's action std after the warm start,
    # every action (None: the checkpoint's; a trained policy's std may be too narrow to explore a new skill)

    def __post_init__(self) -> None:
        if self.max_minutes is not None and not self.max_minutes > 0:
            raise ValueError(f"train.max_minutes must be > 0 (or null: no wall-time limit), got {self.max_minutes}")


def _model(cfg: ModelCfg, class_name: str, **extra: Any) -> dict:
    return {"class_name": class_name, "hidden_dims": list(cfg.hidden_dims), "activation": cfg.activation,
            "obs_normalization": cfg.obs_normalization, **extra}


def _gaussian(init_std: float | tuple[float, ...]) -> dict:
    """rsl-rl's Gaussian head; a per-action std (a list here) becomes a tensor in ``Runner`` once the env's
    action count is known (``per_action_std``)."""
    std = list(init_std) if isinstance(init_std, tuple) else init_std
    return {"class_name": "GaussianDistribution", "init_std": std, "std_type": "scalar"}


def to_rsl_rl(cfg: TrainCfg, run_name: str = "") -> dict:
    """The rsl-rl runner config of PPO training (multi-critic or the single-critic ablation)."""
    a = cfg.algorithm
    algorithm = {
        "class_name": "multicritic_ppo.ppo:MultiCriticPPO" if a.multi_critic else "PPO",
        "learning_rate": a.learning_rate, "schedule": a.schedule, "desired_kl": a.desired_kl,
        "entropy_coef": a.entropy_coef, "value_loss_coef": a.value_loss_coef, "clip_param": a.clip_param,
        "use_clipped_value_loss": a.use_clipped_value_loss, "num_learning_epochs": a.num_learning_epochs,
        "num_mini_batches": a.num_mini_batches, "gamma": a.gamma, "lam": a.lam, "max_grad_norm": a.max_grad_norm,
    }
    if a.group_weights:
        algorithm["group_weights"] = dict(a.group_weights)
    if a.clip_critics_separately:
        algorithm["clip_critics_separately"] = True
    if a.smoothness_coef > 0:
        algorithm["smoothness_coef"] = a.smoothness_coef
        if a.smoothness_joints is not None:
            algorithm["smoothness_joints"] = (a.smoothness_joints if isinstance(a.smoothness_joints, str)
                                              else list(a.smoothness_joints))
    critic = (_model(cfg.critic, "multicritic_ppo.model:MultiCriticModel", batched=a.batched_critics)
              if a.multi_critic else _model(cfg.critic, "MLPModel"))
    return {
        "num_steps_per_env": cfg.num_steps_per_env,
        "save_interval": cfg.save_interval,
        "max_minutes": cfg.max_minutes,
        "obs_groups": {k: list(v) for k, v in cfg.obs_groups.items()},
        "algorithm": algorithm,
        "actor": _model(cfg.actor, "MLPModel", distribution_cfg=_gaussian(a.init_noise_std)),
        "critic": critic,
        "logger": cfg.logger,
        "run_name": run_name,
        "check_for_nan": True,
        "torch_threads": cfg.torch_threads,
        "collect_torch_threads": cfg.collect_torch_threads,
    }


def to_rsl_rl_distillation(cfg: TrainCfg, run_name: str = "") -> dict:
    """The rsl-rl runner config of student distillation; the teacher's model config is the trained actor's
    (its state dict must load strictly)."""
    d = cfg.distillation
    return {
        "num_steps_per_env": cfg.num_steps_per_env,
        "save_interval": cfg.save_interval,
        "max_minutes": cfg.max_minutes,
        "obs_groups": {"student": list(d.student_obs), "teacher": list(d.teacher_obs)},
        "algorithm": {"class_name": "Distillation", "learning_rate": d.learning_rate,
                      "num_learning_epochs": d.num_learning_epochs, "gradient_length": d.gradient_length,
                      "loss_type": d.loss_type, "max_grad_norm": d.max_grad_norm},
        "loss_weights": None if d.loss_weights is None else list(d.loss_weights),
        "student": _model(cfg.actor, "MLPModel", distribution_cfg=_gaussian(d.init_noise_std)),
        "teacher": _model(cfg.actor, "MLPModel", distribution_cfg=_gaussian(cfg.algorithm.init_noise_std)),
        "logger": cfg.logger,
        "run_name": run_name,
        "check_for_nan": True,
        "torch_threads": cfg.torch_threads,
        "collect_torch_threads": cfg.collect_torch_threads,
    }
