"""Evaluating a checkpoint: what ``play.py`` runs, as a library (``scripts/`` and tests use it the same way).

    loading      the checkpoint, its config and its deterministic policy (``load``), the shipped defaults
    environment  the evaluation env: its overrides (flat, no randomization, the fixed fall; one place) and
                 ``make_env`` at the checkpoint's iteration
    options      ``play.py``'s options checked and resolved (``resolve``), and the output folders (``output_dir``)
    modes        one function per mode: suites, video, robustness, compare, targets, deploy_loop, export, viewer

Beneath it: ``envs.eval`` (rollouts, reports, perturbations, the targets and comparison tables, in the env) and
the torch-free ``deploy.suites`` (the one suite table), ``deploy.commander`` (approach, settle, anchoring) and
``deploy.metrics`` (the tracking metrics), which the env rollout and the deploy loop share.

    loaded = load(resolve_checkpoint(checkpoint="checkpoints/anymal_d_arm_stand_cpu/model.pt"))
    env = make_env(loaded.cfg, num_envs=4, device="cpu", iteration=loaded.iteration)
"""

from .environment import EVAL_OVERRIDES, commands_base_velocity, env_overrides, eval_env_cfg, make_env
from .loading import (DEFAULT_CHECKPOINT, DEFAULT_LEGS, DEFAULT_STUDENT, Loaded, checkpoint_info, load, load_config,
                      load_policy, resolve_checkpoint)

__all__ = ["DEFAULT_CHECKPOINT", "DEFAULT_LEGS", "DEFAULT_STUDENT", "EVAL_OVERRIDES", "Loaded", "checkpoint_info",
           "commands_base_velocity", "env_overrides", "eval_env_cfg", "load", "load_config", "load_policy",
           "make_env", "resolve_checkpoint"]
