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
    torch.save({"actor": alg.actor.state_dict(), "critic": alg.critic.state_dict(), "lr": alg.learning_rate,
                "init": init}, os.path.join(out_dir, f"rank{rank}.pt"))
    torch.distributed.destroy_process_group()


if __name__ == "__main__":
    main(sys.argv[1])
