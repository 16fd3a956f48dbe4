"""The training runner: rsl-rl's ``OnPolicyRunner`` with what this codebase needs on top (SPEC 5-6).

  * tells the env the learning iteration before each iteration (``set_learning_iteration``: curricula);
  * logs per-group step rewards, returns and critic value losses (TensorBoard ``Groups/<name>/...``,
    ``Loss/value_<name>``) beside rsl-rl's usual logs; the env's curriculum state comes through its
    ``extras["log"]``;
  * an interrupted run (Ctrl-C, SIGINT) saves its last completed iteration before it stops;
  * checkpoints are written atomically (temp file + rename) with metadata (task, observation sizes,
    actions, reward groups, networks); loading a checkpoint that does not fit says what differs;
    ``iter`` in a checkpoint is the number of completed iterations, so a resumed run continues the count;
  * exports the policy to ONNX and TorchScript with a dynamic batch axis (``multicritic_ppo.export``);
  * multi-process training (torchrun) on CPUs with gloo, on GPUs with NCCL as in rsl-rl;
  * torch threads per phase: ``collect_torch_threads`` (default 1) while the env steps, ``torch_threads``
    (default: every CPU) for the update (see ``benchmarks/train_throughput.py`` for why).
The same runner drives teacher training (``MultiCriticPPO`` or the stock ``PPO`` ablation) and student
distillation (rsl-rl ``Distillation``).
"""

from __future__ import annotations

import json
import os
import time

import torch
from rsl_rl.algorithms import Distillation
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils import check_nan

from cfg.loader import ABSENT, dict_diff

from .export import export_policy
from .ppo import MultiCriticPPO


def _rss_mb() -> float:
    """Resident set size of this process [MB] (Linux /proc; 0 elsewhere)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


class CheckpointMismatch(ValueError):
    """A checkpoint that does not fit the task or the networks of this run."""


def describe_mismatch(saved: dict, current: dict) -> list[str]:
    """Lines 'key: checkpoint X, this run Y' for every differing metadata entry."""
    return [f"{key}: checkpoint {_repr(a)}, this run {_repr(b)}" for key, a, b in dict_diff(saved, current)]


def _repr(value) -> str:
    return "<absent>" if value is ABSENT else repr(value)


class Runner(OnPolicyRunner):
    def __init__(self, env, train_cfg: dict, log_dir: str | None = None, device: str = "cpu",
                 meta: dict | None = None) -> None:
        super().__init__(env, train_cfg, log_dir, device)
        self.meta = dict(meta or {})
        obs = self.env.get_observations()
        self.meta.update({
            "obs": {k: int(v.shape[-1]) for k, v in obs.items()},
            "num_actions": int(self.env.num_actions),
            "algorithm": train_cfg["algorithm"]["class_name"],
            "networks": {k: {kk: vv for kk, vv in train_cfg[k].items() if kk in ("class_name", "hidden_dims",
                                                                                  "activation", "obs_normalization")}
                         for k in ("actor", "critic", "student", "teacher") if k in train_cfg},
            "obs_groups": train_cfg["obs_groups"],
            "reward_groups": list(getattr(self.env, "reward_group_names", [])),
        })

    # ------------------------------------------------------------------------------------- learning
    def learn(self, num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
        if isinstance(self.alg, Distillation) and not self.alg.teacher_loaded:
            raise ValueError("no teacher loaded: pass --teacher <run dir or checkpoint> to distil a student")
        if init_at_random_ep_len:
            self.env.episode_length_buf = torch.randint_like(
                self.env.episode_length_buf, high=int(self.env.max_episode_length))
        obs = self.env.get_observations().to(self.device)
        self.alg.train_mode()
        if self.is_distributed:
            self.alg.broadcast_parameters()
        self.logger.init_logging_writer()
        start_it = self.current_learning_iteration
        total_it = start_it + num_learning_iterations
        try:
            self._loop(obs, start_it, total_it)
        except KeyboardInterrupt:  # Ctrl-C / SIGINT: keep what was learned
            if self.logger.writer is not None and self.current_learning_iteration > start_it:
                path = os.path.join(self.logger.log_dir, f"model_{self.current_learning_iteration - 1}.pt")
                self.save(path)
                print(f"\ninterrupted: saved {path}")
        finally:
            if self.logger.writer is not None:
                self.logger.stop_logging_writer()

    def _loop(self, obs, start_it: int, total_it: int) -> None:
        for it in range(start_it, total_it):
            self._set_env_iteration(it)
            torch.set_num_threads(self._threads("collect_torch_threads", 1))
            obs, collect_time, stats = self._rollout(obs)
            torch.set_num_threads(self._threads("torch_threads", 0))
            start = time.time()
            loss_dict = self.alg.update()
            learn_time = time.time() - start
            self.current_learning_iteration = it + 1
            self.logger.log(it=it, start_it=start_it, total_it=total_it, collect_time=collect_time,
                            learn_time=learn_time, loss_dict=loss_dict, learning_rate=self.alg.learning_rate,
                            action_std=self.alg.get_policy().output_std, rnd_weight=None)
            self._log_groups(it, stats)
            if self.logger.writer is not None and (it % self.cfg["save_interval"] == 0 or it == total_it - 1):
                self.save(os.path.join(self.logger.log_dir, f"model_{it}.pt"))

    def _rollout(self, obs):
        """Collect ``num_steps_per_env`` steps and compute the returns; (obs, seconds, group stats)."""
        start = time.time()
        with torch.inference_mode():
            for _ in range(self.cfg["num_steps_per_env"]):
                actions = self.alg.act(obs)
                obs, rewards, dones, extras = self.env.step(actions.to(self.env.device))
                if self.cfg.get("check_for_nan", True):
                    check_nan(obs, rewards, dones)
                obs, rewards, dones = obs.to(self.device), rewards.to(self.device), dones.to(self.device)
                self.alg.process_env_step(obs, rewards, dones, extras)
                self.logger.process_env_step(rewards, dones, extras, None)
            collect_time = time.time() - start
            self.alg.compute_returns(obs)
        return obs, collect_time, self._group_stats()

    def _group_stats(self) -> dict[str, float]:
        """Mean step reward and return of every reward group over the rollout (multi-critic only)."""
        if not isinstance(self.alg, MultiCriticPPO):
            return {}
        st, stats = self.alg.storage, {}
        rewards, returns = st.group_rewards.mean(dim=(0, 1)), st.returns.mean(dim=(0, 1))
        adv_std = st.group_advantages.flatten(0, 1).std(dim=0)
        for g, name in enumerate(self.alg.group_names):
            stats[f"Groups/{name}/step_reward"] = rewards[g].item()
            stats[f"Groups/{name}/return"] = returns[g].item()
            stats[f"Groups/{name}/advantage_std"] = adv_std[g].item()
        return stats

    def _log_groups(self, it: int, stats: dict[str, float]) -> None:
        """Per-group statistics and the resident memory of the process (``Perf/rss_mb``)."""
        if self.logger.writer is None:
            return
        for key, value in stats.items():
            self.logger.writer.add_scalar(key, value, it)
        self.logger.writer.add_scalar("Perf/rss_mb", _rss_mb(), it)

    def _threads(self, key: str, default: int) -> int:
        from envs.physics import default_num_threads

        return int(self.cfg.get(key, default)) or default_num_threads()

    def _set_env_iteration(self, it: int) -> None:
        setter = getattr(self.env, "set_learning_iteration", None)
        if setter is not None:
            setter(it)

    # --------------------------------------------------------------------------------- checkpoints
    def save(self, path: str, infos: dict | None = None) -> None:
        """Write the checkpoint atomically: a crash mid-write never leaves a truncated file."""
        saved = self.alg.save()
        saved.update({"iter": self.current_learning_iteration, "infos": infos, "meta": self.meta})
        tmp = f"{path}.tmp"
        torch.save(saved, tmp)
        os.replace(tmp, path)

    def check_checkpoint(self, loaded: dict, path: str, allow_other_task: bool = False) -> None:
        """Raise ``CheckpointMismatch`` naming every difference between the checkpoint and this run."""
        saved = dict(loaded.get("meta") or {})
        current = dict(self.meta)
        if allow_other_task:
            saved.pop("task", None)
            current.pop("task", None)
        if not saved:
            raise CheckpointMismatch(f"{path} has no metadata: it was not written by this codebase's runner")
        diff = describe_mismatch(saved, current)
        if diff:
            raise CheckpointMismatch(f"{path} does not fit this run:\n  " + "\n  ".join(diff))

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True, map_location: str | None = None,
             allow_other_task: bool = False) -> dict:
        """Load a checkpoint of this task and networks (parameters, optimizer, normalisers, iteration)."""
        loaded = torch.load(path, weights_only=False, map_location=map_location or self.device)
        self.check_checkpoint(loaded, path, allow_other_task)
        if self.alg.load(loaded, load_cfg, strict):
            self.current_learning_iteration = loaded["iter"]
        return loaded["infos"]

    def load_teacher(self, path: str) -> None:
        """Load a trained actor as the distillation teacher; its network must equal the teacher config."""
        loaded = torch.load(path, weights_only=False, map_location=self.device)
        saved = (loaded.get("meta") or {}).get("networks", {}).get("actor")
        teacher = self.meta["networks"]["teacher"]
        if saved is None:
            raise CheckpointMismatch(f"{path} holds no trained actor written by this codebase's runner")
        diff = describe_mismatch({k: v for k, v in saved.items() if k != "class_name"},
                                 {k: v for k, v in teacher.items() if k != "class_name"})
        if diff:
            raise CheckpointMismatch(f"teacher {path} does not fit the teacher network:\n  " + "\n  ".join(diff))
        self.alg.load(loaded, {"teacher": True}, strict=True)

    def export(self, out_dir: str, formats=("onnx", "jit")) -> dict[str, str]:
        """Export the policy (actor or student) with its observation normaliser; the ONNX file carries the
        deployment card (env config, observation groups, command frame) that ``deploy`` reads."""
        policy = self.alg.get_policy()
        frame = getattr(self.env, "control_frame_at", lambda it: True)(self.current_learning_iteration)
        card = {"env_cfg": json.dumps(getattr(self.env, "cfg", {})), "obs_groups": json.dumps(list(policy.obs_groups)),
                "use_control_frame": "true" if frame else "false", "iteration": str(self.current_learning_iteration)}
        return export_policy(policy, out_dir, formats, metadata=card)

    # ------------------------------------------------------------------------------ multi-process
    def _configure_multi_gpu(self) -> None:
        """rsl-rl's torchrun set-up, extended to CPU processes (gloo): WORLD_SIZE > 1 turns it on."""
        self.gpu_world_size = int(os.getenv("WORLD_SIZE", "1"))
        self.is_distributed = self.gpu_world_size > 1
        if not self.is_distributed or torch.device(self.device).type != "cpu":
            return super()._configure_multi_gpu()
        self.gpu_local_rank = int(os.getenv("LOCAL_RANK", "0"))
        self.gpu_global_rank = int(os.getenv("RANK", "0"))
        self.cfg["multi_gpu"] = {"global_rank": self.gpu_global_rank, "local_rank": self.gpu_local_rank,
                                 "world_size": self.gpu_world_size}
        if not torch.distributed.is_initialized():
            torch.distributed.init_process_group(backend="gloo", rank=self.gpu_global_rank,
                                                 world_size=self.gpu_world_size)
