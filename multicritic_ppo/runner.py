"""The training runner: rsl-rl's ``OnPolicyRunner`` (rsl-rl-lib 6.1) with what this codebase needs on top
(docs/design.md, "Run folders and checkpoints"). ``learn`` is rsl-rl's own loop; this class adds, through its
hooks:

  * the env is told the learning iteration before each iteration (``set_learning_iteration``: curricula),
    first in ``learn`` and then from an rsl-rl iteration callback; a distilled student's env goes on from its
    teacher's last iteration (``curriculum_offset``, kept in the checkpoint): the student learns, and is
    evaluated, on the commands, frames and terminations the teacher ended its training with;
  * per-group logs come from ``MultiCriticPPO``: ``Groups/<name>/{step_reward,return,advantage_std,
    episode_reward}``, ``Loss/value_<name>``, ``Critics/grad_norm_<name>``, ``Critics/clip_coef`` and
    ``Policy/update_kl`` beside rsl-rl's usual logs; the env's curriculum state comes through its
    ``extras["log"]``; ``Perf/rss_mb`` is the resident memory of the process;
  * an interrupted run (Ctrl-C / SIGINT; ``train.py`` turns SIGTERM into the same) saves its last completed
    iteration before it stops;
  * a wall-time budget (``max_minutes``): the run's training wall time, summed over its sittings, is kept in
    every checkpoint (``wall_s``) and logged (``Perf/training_wall_min``); the run stops, saved, after the
    iteration that reaches the budget (equal-wall-time comparisons);
  * checkpoints are written atomically (temp file + rename) with metadata (task, observation sizes,
    actions, reward groups, networks), tensors and plain data only, and read as data (``read_checkpoint``:
    torch's weights-only unpickler, so a crafted file runs no code); loading a checkpoint that does not fit says
    what differs;
    ``iterations`` in a checkpoint is the number of completed iterations (rsl-rl's ``iter`` is the last
    one's index), so a resumed run continues the count; checkpoints of the rsl-rl 5 runner still load;
  * exports the policy to ONNX and TorchScript with a dynamic batch axis (``multicritic_ppo.export``);
  * multi-process training (torchrun) on CPUs with gloo, on GPUs with NCCL as in rsl-rl;
  * torch threads per phase: ``collect_torch_threads`` (default 1) while the env steps, ``torch_threads``
    (default: every CPU) for the update (see ``benchmarks/train_throughput.py`` for why).
The same runner drives teacher training (``MultiCriticPPO`` or the stock ``PPO`` ablation) and student
distillation (rsl-rl ``Distillation``; its behaviour loss optionally weighted per action,
``train.distillation.loss_weights``).
"""

from __future__ import annotations

import json
import os
import re
import time

import torch
from rsl_rl.algorithms import Distillation
from rsl_rl.runners import OnPolicyRunner

from cfg.files import atomic_path
from cfg.loader import ABSENT, dict_diff

from .export import export_policy


def _num_cpus() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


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


def completed_iterations(checkpoint: dict) -> int:
    """The number of learning iterations a checkpoint (a loaded dict) was trained for. Checkpoints written on
    rsl-rl 6 carry it as ``iterations``; those of the rsl-rl 5 runner (no ``iterations``) stored it in ``iter``."""
    if "iterations" in checkpoint:
        return int(checkpoint["iterations"])
    return int(checkpoint.get("iter") or 0)


def curriculum_iteration(checkpoint: dict) -> int:
    """The learning iteration whose curricula a checkpoint's policy was trained at last: its completed
    iterations, plus (a student's) the iterations of the teacher it was distilled from (``curriculum_offset``)."""
    return completed_iterations(checkpoint) + int(checkpoint.get("curriculum_offset", 0))


class CheckpointMismatch(ValueError):
    """A checkpoint that does not fit the task or the networks of this run, or is no checkpoint at all."""


class DeviceUnavailable(ValueError):
    """A torch device this machine cannot use (or no device at all)."""


def check_device(name: str) -> str:
    """``name`` when torch can use that device here; else ``DeviceUnavailable`` saying why and what to use."""
    try:
        device = torch.device(name)
    except (RuntimeError, TypeError) as err:
        raise DeviceUnavailable(f"'{name}' is not a torch device; use cpu, cuda or cuda:<index>") from err
    if device.type == "cuda":
        count = torch.cuda.device_count() if torch.cuda.is_available() else 0
        if count == 0:
            raise DeviceUnavailable(f"device '{name}': this torch ({torch.__version__}) sees no CUDA GPU; use --device cpu")
        if device.index is not None and device.index >= count:
            raise DeviceUnavailable(f"device '{name}': this machine has {count} CUDA GPU(s), cuda:0..cuda:{count - 1}")
    elif device.type != "cpu":
        raise DeviceUnavailable(f"device '{name}': only cpu and cuda devices are supported")
    return name


def read_checkpoint(path: str, map_location: str = "cpu") -> dict:
    """A checkpoint read as data: ``torch.load(weights_only=True)`` rebuilds tensors and plain containers only, so
    a crafted file cannot run code when it is unpickled. A missing, truncated or foreign file, or one holding other
    objects, is a ``CheckpointMismatch`` (``FileNotFoundError`` for a missing one) that says which."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no checkpoint file '{path}'")
    try:
        loaded = torch.load(path, weights_only=True, map_location=map_location)
    except Exception as err:  # torch raises RuntimeError / UnpicklingError / EOFError for a damaged file
        found = re.search(r"Unsupported global: GLOBAL (\S+)", str(err))
        if found:  # a pickled object: rebuilding it would call that function
            raise CheckpointMismatch(f"{path} is not loaded: it holds a Python object ({found.group(1)}), not only "
                                     "tensors and plain data, and rebuilding it could run code") from err
        raise CheckpointMismatch(f"{path} is not a readable checkpoint (truncated or not written by torch.save): "
                                 f"{_load_error(err)}") from err
    if not isinstance(loaded, dict):
        raise CheckpointMismatch(f"{path} holds a {type(loaded).__name__}, not a checkpoint dict")
    return loaded


def _load_error(err: Exception) -> str:
    """``<ErrorType>: <first line>`` of a failed ``torch.load``; of the weights-only unpickler its own reason (the
    lines before it advise a load that could run code); what a TorchScript export is."""
    text = str(err)
    if "TorchScript archive" in text:
        return "it is a TorchScript export (exports/policy.pt), not a checkpoint: give a model_<it>.pt"
    own = re.search(r"WeightsUnpickler error:\s*(\S[^\n]*)", text)
    line = own.group(1) if own else (text.splitlines()[0] if text else "")
    return f"{type(err).__name__}: {line}"


def describe_mismatch(saved: dict, current: dict) -> list[str]:
    """Lines 'key: checkpoint X, this run Y' for every differing metadata entry."""
    return [f"{key}: checkpoint {_repr(a)}, this run {_repr(b)}" for key, a, b in dict_diff(saved, current)]


def _repr(value) -> str:
    return "<absent>" if value is ABSENT else repr(value)


class WallTimeReached(Exception):
    """Raised after the log of the iteration at which the run's training wall time reached ``max_minutes``."""


def per_action_std(train_cfg: dict, num_actions: int) -> None:
    """Turn a per-action ``init_std`` list of the Gaussian heads into the tensor rsl-rl multiplies (in place),
    after checking that it has one value per action."""
    for key in ("actor", "student", "teacher"):
        dist = (train_cfg.get(key) or {}).get("distribution_cfg") or {}
        std = dist.get("init_std")
        if isinstance(std, (list, tuple)):
            if len(std) != num_actions:
                raise ValueError(f"{key}: init_noise_std has {len(std)} values, the env has {num_actions} actions "
                                 "(give one value, or one per action in the env's action order)")
            dist["init_std"] = torch.tensor(std, dtype=torch.float32)


def weighted_loss(loss_fn, weights: torch.Tensor):
    """``loss_fn`` (rsl-rl's mse / huber, mean-reduced) weighted per action i, normalised by the mean weight:
        L = mean_{samples, i}(w_i l(a_i, a*_i)) / mean_i(w_i)
    (uniform weights: ``loss_fn`` itself). ``weights`` on the actions' device."""
    w = weights / weights.mean()

    def loss(actions: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        return (w * loss_fn(actions, target, reduction="none")).mean()

    return loss


class Runner(OnPolicyRunner):
    def __init__(self, env, train_cfg: dict, log_dir: str | None = None, device: str = "cpu",
                 meta: dict | None = None) -> None:
        per_action_std(train_cfg, int(env.num_actions))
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
        weights = train_cfg.get("loss_weights")
        if isinstance(self.alg, Distillation) and weights is not None:
            if len(weights) != int(env.num_actions):
                raise ValueError(f"train.distillation.loss_weights has {len(weights)} values, the env has "
                                 f"{int(env.num_actions)} actions (one per action, in the env's action order)")
            self.alg.loss_fn = weighted_loss(self.alg.loss_fn, torch.tensor(weights, dtype=torch.float32,
                                                                            device=self.device))
        self.iteration_callbacks.append(Runner._after_iteration)
        self.alg.update = self._update_on_threads(self.alg.update)
        self.logger.log = self._stop_after_log(self.logger.log)
        self.curriculum_offset = 0  # added to the iteration the env's curricula see (a student's: its teacher's)
        self.wall_s_before = 0.0  # training wall time of the earlier sittings (a resumed checkpoint's wall_s)
        self._learn_started: float | None = None
        self._budget_reached = False

    # ------------------------------------------------------------------------------------- learning
    @property
    def completed_iterations(self) -> int:
        """Learning iterations done so far (rsl-rl's ``current_learning_iteration`` is the last one's index)."""
        return 0 if self.current_learning_iteration is None else self.current_learning_iteration + 1

    @property
    def training_wall_s(self) -> float:
        """Seconds spent in ``learn`` by this run, every sitting (earlier ones from the resumed checkpoint)."""
        now = 0.0 if self._learn_started is None else time.monotonic() - self._learn_started
        return self.wall_s_before + now

    def _budget_s(self) -> float | None:
        minutes = self.cfg.get("max_minutes")
        return None if minutes is None else 60.0 * minutes

    def learn(self, num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
        """rsl-rl's ``OnPolicyRunner.learn``, with the env told the iteration before each one, torch threads set
        per phase, Ctrl-C (SIGINT) saving the last completed iteration, and the wall-time budget."""
        if isinstance(self.alg, Distillation) and not self.alg.teacher_loaded:
            raise ValueError("no teacher loaded: pass --teacher <run dir or checkpoint> to distil a student")
        budget = self._budget_s()
        if budget is not None and self._any_rank(self.wall_s_before >= budget):
            print(f"the wall-time budget of {budget / 60:.1f} min is spent ({self.wall_s_before / 60:.1f} min "
                  f"trained): nothing to do")
            return
        start = self.completed_iterations
        self._set_env_iteration(start)
        torch.set_num_threads(self._threads("collect_torch_threads", 1))
        self._learn_started, self._budget_reached = time.monotonic(), False
        try:
            super().learn(num_learning_iterations, init_at_random_ep_len)
        except (KeyboardInterrupt, WallTimeReached) as stop:  # keep what was learned
            if self.logger.writer is not None and self.completed_iterations > start:
                path = os.path.join(self.logger.log_dir, f"model_{self.current_learning_iteration}.pt")
                self.save(path)
                why = "interrupted" if isinstance(stop, KeyboardInterrupt) else (
                    f"wall-time budget of {budget / 60:.1f} min reached after {self.completed_iterations} iterations")
                print(f"\n{why}: saved {path}")
        finally:
            self.wall_s_before, self._learn_started = self.training_wall_s, None
            torch.set_num_threads(self._threads("torch_threads", 0))

    @staticmethod
    def _after_iteration(runner: "Runner", it: int, loss_dict: dict, stats_dict: dict) -> None:
        """rsl-rl iteration callback (after the update, before the log): the curricula move to the next
        iteration; the resident memory of the process goes into the logged stats (``Perf/rss_mb``)."""
        runner._set_env_iteration(it + 1)
        stats_dict["Perf/rss_mb"] = _rss_mb()
        stats_dict["Perf/training_wall_min"] = runner.training_wall_s / 60.0
        budget = runner._budget_s()
        runner._budget_reached = budget is not None and runner._any_rank(runner.training_wall_s >= budget)

    def _any_rank(self, flag: bool) -> bool:
        """``flag`` on any process (an all-reduce under torchrun): every rank takes the same decision, or one would
        wait forever in the next collective for a rank that stopped."""
        if not self.is_distributed:
            return flag
        value = torch.tensor([float(flag)], device=self.device)
        torch.distributed.all_reduce(value, op=torch.distributed.ReduceOp.MAX)
        return bool(value.item())

    def _stop_after_log(self, log):
        """``logger.log`` that raises ``WallTimeReached`` after logging the iteration that spent the budget (the
        callbacks run before the log in rsl-rl's loop, so the stop waits for it; ``learn`` then saves)."""
        def log_then_stop(*args, **kwargs):
            log(*args, **kwargs)
            if self._budget_reached:
                raise WallTimeReached()

        return log_then_stop

    def _update_on_threads(self, update):
        """``alg.update`` run on ``torch_threads`` threads, the rollout afterwards on ``collect_torch_threads``:
        rsl-rl's learn() has no hook between collection and update, so the runner wraps the update."""
        def update_on_threads():
            torch.set_num_threads(self._threads("torch_threads", 0))
            try:
                return update()
            finally:
                torch.set_num_threads(self._threads("collect_torch_threads", 1))

        return update_on_threads

    def _threads(self, key: str, default: int) -> int:
        return int(self.cfg.get(key, default)) or _num_cpus()

    def _set_env_iteration(self, it: int) -> None:
        setter = getattr(self.env, "set_learning_iteration", None)
        if setter is not None:
            setter(it + self.curriculum_offset)

    # --------------------------------------------------------------------------------- checkpoints
    def save(self, path: str, infos: dict | None = None) -> None:
        """Write the checkpoint atomically: a crash mid-write never leaves a truncated file. Beside rsl-rl's
        ``iter`` (the last completed iteration's index) it holds ``iterations``, the number completed."""
        saved = self.alg.save()
        saved.update({"iter": self.current_learning_iteration, "iterations": self.completed_iterations,
                      "wall_s": self.training_wall_s, "curriculum_offset": self.curriculum_offset, "infos": infos,
                      "meta": self.meta})
        if hasattr(self.env, "env_state"):  # e.g. the terrain curriculum's levels, so a resume goes on from them
            saved["env_state"] = self.env.env_state()
        with atomic_path(path) as tmp:
            torch.save(saved, tmp)
        self.logger.save_model(path, self.current_learning_iteration)  # uploads where W&B / Neptune log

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
        loaded = read_checkpoint(path, map_location or self.device)
        self.check_checkpoint(loaded, path, allow_other_task)
        if self.alg.load(loaded, load_cfg, strict):
            self._learning_rate_from_config()
            done = completed_iterations(loaded)
            self.current_learning_iteration = done - 1 if done > 0 else None
            self.wall_s_before = float(loaded.get("wall_s", 0.0))  # 0 for checkpoints older than the field
            self.curriculum_offset = int(loaded.get("curriculum_offset", 0))
            said = self.env.load_env_state(loaded["env_state"]) if "env_state" in loaded and hasattr(
                self.env, "load_env_state") else None
            if said:
                print(f"{os.path.basename(path)}: {said}")
        return loaded["infos"]

    def _learning_rate_from_config(self) -> None:
        """After an optimizer's state is loaded: a fixed learning rate (Distillation, PPO's ``fixed`` schedule) is
        this run's config's. torch restores the saved one with the moments; rsl-rl's Distillation would keep it
        while logging the config's, its PPO would keep it silently. An ``adaptive`` schedule goes on from the
        saved, adapted rate (rsl-rl's PPO)."""
        alg_cfg = self.cfg["algorithm"]
        if alg_cfg.get("schedule", "fixed") == "adaptive":
            return
        self.alg.learning_rate = float(alg_cfg["learning_rate"])
        for group in self.alg.optimizer.param_groups:
            group["lr"] = self.alg.learning_rate

    def warm_start(self, path: str, action_std: float | None = None) -> None:
        """Start from the actor and critics (with their normalisers and the actor's noise, or ``action_std`` for
        every action) of a checkpoint of any task whose observations, actions, networks and reward groups are
        this run's; the optimizer and the iteration count stay fresh (``train.init_checkpoint``)."""
        if action_std is not None and not action_std > 0:
            raise ValueError(f"train.init_action_std must be > 0 (or null: the checkpoint's), got {action_std}")
        loaded = read_checkpoint(path, self.device)
        self.check_checkpoint(loaded, path, allow_other_task=True)
        self.alg.load(loaded, {"actor": True, "critic": True}, strict=True)
        if action_std is not None:
            with torch.no_grad():
                self.alg.actor.distribution.std_param.fill_(action_std)

    def load_teacher(self, path: str) -> None:
        """Load a trained actor as the distillation teacher; its network must equal the teacher config. The
        student's env goes on from the teacher's curricula: its iteration counts on from the teacher's last."""
        loaded = read_checkpoint(path, self.device)
        saved = (loaded.get("meta") or {}).get("networks", {}).get("actor")
        teacher = self.meta["networks"]["teacher"]
        if saved is None:
            raise CheckpointMismatch(f"{path} holds no trained actor written by this codebase's runner")
        diff = describe_mismatch({k: v for k, v in saved.items() if k != "class_name"},
                                 {k: v for k, v in teacher.items() if k != "class_name"})
        if diff:
            raise CheckpointMismatch(f"teacher {path} does not fit the teacher network:\n  " + "\n  ".join(diff))
        self.alg.load(loaded, {"teacher": True}, strict=True)
        self.curriculum_offset = curriculum_iteration(loaded)

    def export(self, out_dir: str, formats=("onnx", "jit")) -> dict[str, str]:
        """Export the policy (actor or student) with its observation normaliser; the ONNX file carries the
        deployment card (env config, observation groups, command frame, iteration, task) that ``deploy`` reads."""
        policy = self.alg.get_policy()
        done = self.completed_iterations
        frame = getattr(self.env, "control_frame_at", lambda it: True)(done + self.curriculum_offset)
        card = {"env_cfg": json.dumps(getattr(self.env, "cfg", {})), "obs_groups": json.dumps(list(policy.obs_groups)),
                "use_control_frame": "true" if frame else "false", "iteration": str(done),
                "task": str(self.meta.get("task") or "")}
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
