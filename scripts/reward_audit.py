"""Which reward does a fixed policy earn under each physics setting? Per-term reward rates in the training env.

    python scripts/reward_audit.py --checkpoint checkpoints/anymal_d_arm_stand_cpu/model.pt
    python scripts/reward_audit.py --checkpoint A.pt --checkpoint B.pt --physics paper cpu_pgs cpu_newton
    python scripts/reward_audit.py --checkpoint A.pt --zero-actions --noise 1.0   # an untrained policy's actions

For each checkpoint and physics setting (``PHYSICS``: dotted overrides on top of the checkpoint's saved config)
the training env -- the run's task config with its curricula at the checkpoint's iteration, randomization,
resets and terminations as in training -- runs ``--envs`` envs for ``--seconds`` with the deterministic
policy's actions (or zero actions, ``--zero-actions``) plus Gaussian noise of std ``--noise``, from the same
seed under every setting. Per reward term k it prints the rate

    R_k = (1 / (N T)) sum_t sum_n w_k r_k(n, t) dt_c / T_s   [reward per second of an env]

(``RewardManager.last_terms``: weight x group scale x control period; T steps, N envs, T_s = T dt_c), their
sum, and the terminations (falls, not time-outs) per env-minute. Reading: the same policy earning the same
rates under two physics settings means the learning sees the same reward landscape around that behaviour; a
policy that out-earns another under every setting is what the recipe prefers, whatever the physics.
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import diagnose_policy  # noqa: E402  (its ``load``: a checkpoint as play.py loads it)

from benchmarks.train_throughput import CPU_PHYSICS, CPU_PHYSICS_NEWTON, PAPER_PHYSICS  # noqa: E402

PHYSICS = {"paper": PAPER_PHYSICS, "cpu_pgs": CPU_PHYSICS, "cpu_newton": CPU_PHYSICS_NEWTON}


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", action="append", required=True, help="a model_<it>.pt (repeatable)")
    p.add_argument("--physics", nargs="+", default=list(PHYSICS), choices=list(PHYSICS))
    p.add_argument("--envs", type=int, default=256)
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--noise", type=float, default=0.0, help="std of Gaussian noise added to the actions")
    p.add_argument("--zero-actions", action="store_true", help="zero actions (plus --noise): an untrained policy")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("overrides", nargs="*", help="dotted overrides of every checkpoint's config")
    return p.parse_args(argv)


def reward_rates(policy, cfg, iteration: int, physics, num_envs: int, seconds: float, noise: float = 0.0,
                 zero_actions: bool = False, seed: int = 0):
    """(term names, (K,) reward per second of each term, terminations per env-minute) of the policy in the
    training env of ``cfg`` with the ``physics`` overrides."""
    import torch

    from cfg.loader import to_dict
    from envs import LocoManipEnv, RslRlVecEnv
    from envs.tasks import task_from_dict

    env_cfg = task_from_dict(to_dict(cfg), [f"env.sim.num_envs={num_envs}", f"env.sim.seed={seed}", *physics]).env
    env = LocoManipEnv(env_cfg, device="cpu")
    env.set_iteration(iteration)
    vec = RslRlVecEnv(env)
    steps = max(1, round(seconds / env.step_dt))
    noise_gen = torch.Generator().manual_seed(seed)
    sums, falls = torch.zeros(len(env.rewards.term_names)), 0
    obs = vec.get_observations()
    with torch.inference_mode():
        for _ in range(steps):
            actions = policy(obs) * (0.0 if zero_actions else 1.0)
            if noise > 0:
                actions = actions + noise * torch.randn(actions.shape, generator=noise_gen)
            obs, _, dones, extras = vec.step(actions)
            sums += env.rewards.last_terms.mean(dim=0)
            falls += int((dones & ~extras["time_outs"]).sum())
    duration = steps * env.step_dt  # [s]
    return list(env.rewards.term_names), sums / duration, falls / (num_envs * duration / 60.0)


def table(columns: dict[str, tuple], names: list[str]) -> str:
    """Markdown: a row per term (reward per second), the total, the terminations per env-minute."""
    lines = ["| term | " + " | ".join(columns) + " |", "|---" * (len(columns) + 1) + "|"]
    lines += [f"| {n} | " + " | ".join(f"{rates[k]:.4f}" for rates, _ in columns.values()) + " |"
              for k, n in enumerate(names)]
    lines.append("| total | " + " | ".join(f"{float(rates.sum()):.4f}" for rates, _ in columns.values()) + " |")
    lines.append("| terminations per env-minute | " + " | ".join(f"{f:.3f}" for _, f in columns.values()) + " |")
    return "\n".join(lines)


def main(argv=None) -> dict[str, tuple]:
    """Print the per-checkpoint totals and the table; return the columns: "<checkpoint> @ <physics>" ->
    ((K,) reward per second per term, terminations per env-minute)."""
    import torch

    args = parse_args(argv)
    columns, names = {}, None
    for checkpoint in args.checkpoint:
        policy, cfg, iteration, _ = diagnose_policy.load(
            diagnose_policy.parse_args(["--checkpoint", checkpoint, *args.overrides]))
        label = os.path.basename(os.path.dirname(os.path.abspath(checkpoint))) + "/" + os.path.basename(checkpoint)
        for physics in args.physics:
            torch.manual_seed(args.seed)
            names, rates, falls = reward_rates(policy, cfg, iteration, PHYSICS[physics], args.envs, args.seconds,
                                               args.noise, args.zero_actions, args.seed)
            columns[f"{label} @ {physics}"] = (rates, falls)
            print(f"{label} (iteration {iteration}) @ {physics}: total {float(rates.sum()):.4f} per s, "
                  f"{falls:.3f} terminations per env-minute", flush=True)
    actions = ("zero actions" if args.zero_actions else "the deterministic policy") + \
        (f" + noise std {args.noise}" if args.noise > 0 else "")
    print(f"\nreward per second of an env (weighted), {args.envs} envs x {args.seconds} s, training env, {actions}:\n")
    print(table(columns, names))
    return columns


if __name__ == "__main__":
    from cfg.cli import run_cli

    run_cli(main)
