"""One rank of the 2-process CPU training test (launched by test_distributed.py through torchrun)."""

import os
import sys

import torch

import envs
from envs.tasks import load_task
from multicritic_ppo import Runner, to_rsl_rl


def main(out_dir: str) -> None:
    rank = int(os.environ["RANK"])
    torch.manual_seed(rank)  # different initial weights per rank: the broadcast must align them
    cfg = load_task("anymal_d_arm_stand", ["env.sim.num_envs=4", f"env.sim.seed={rank}", "train.num_steps_per_env=8",
                                           "train.actor.hidden_dims=[32, 32]", "train.critic.hidden_dims=[32, 32]"])
    env = envs.RslRlVecEnv(envs.LocoManipEnv(cfg.env))
    runner = Runner(env, to_rsl_rl(cfg.train), log_dir=None, device="cpu", meta={"task": "anymal_d_arm_stand"})
    alg = runner.alg
    init = {"actor": {k: v.clone() for k, v in alg.actor.state_dict().items()},
            "critic": {k: v.clone() for k, v in alg.critic.state_dict().items()}}
    runner.learn(2)
    trained = {"actor": {k: v.clone() for k, v in alg.actor.state_dict().items()},
               "critic": {k: v.clone() for k, v in alg.critic.state_dict().items()}}
    # a wall-time budget spent on rank 0 only (1e-9 min; rank 1's is 1e6 min): both ranks stop together, after
    # one more iteration of a second sitting -- a rank that went on would wait forever in the next all-reduce
    runner.cfg["max_minutes"] = 1e-9 if rank == 0 else 1e6
    runner.wall_s_before = 0.0
    runner.learn(5)
    torch.save({**trained, "lr": alg.learning_rate, "init": init, "iterations": runner.completed_iterations},
               os.path.join(out_dir, f"rank{rank}.pt"))
    torch.distributed.destroy_process_group()


if __name__ == "__main__":
    main(sys.argv[1])
