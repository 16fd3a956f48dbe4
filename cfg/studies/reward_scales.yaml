# Claim 2 of the paper: the multi-critic's insensitivity to the reward groups' scales. Each group's scale at
# x5 and x10 (x1 is the `multi` / `single` run of single_vs_multi_stand, shared), single vs multi critic, on the
# stand recipe (15 min).
description: "each reward group's scale x1 / x5 / x10, single vs multi critic, stand recipe"
minutes: 15
train_args: [--max_iterations, "100000"]  # equal wall time: the recipe's 751-iteration cap (about 15 min here) off
seeds: [1, 2, 3]
variants:
  multi: {task: anymal_d_arm_stand_cpu}
  single: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.multi_critic=false, "train.algorithm.group_weights={}"]}
  multi_loco_x5: {task: anymal_d_arm_stand_cpu, overrides: [env.rewards.loco.scale=5]}
  multi_loco_x10: {task: anymal_d_arm_stand_cpu, overrides: [env.rewards.loco.scale=10]}
  multi_mani_x5: {task: anymal_d_arm_stand_cpu, overrides: [env.rewards.mani.scale=5]}
  multi_mani_x10: {task: anymal_d_arm_stand_cpu, overrides: [env.rewards.mani.scale=10]}
  multi_cs_x5: {task: anymal_d_arm_stand_cpu, overrides: [env.rewards.cs.scale=5]}
  multi_cs_x10: {task: anymal_d_arm_stand_cpu, overrides: [env.rewards.cs.scale=10]}
  single_loco_x5: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.multi_critic=false, "train.algorithm.group_weights={}", env.rewards.loco.scale=5]}
  single_loco_x10: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.multi_critic=false, "train.algorithm.group_weights={}", env.rewards.loco.scale=10]}
  single_mani_x5: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.multi_critic=false, "train.algorithm.group_weights={}", env.rewards.mani.scale=5]}
  single_mani_x10: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.multi_critic=false, "train.algorithm.group_weights={}", env.rewards.mani.scale=10]}
  single_cs_x5: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.multi_critic=false, "train.algorithm.group_weights={}", env.rewards.cs.scale=5]}
  single_cs_x10: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.multi_critic=false, "train.algorithm.group_weights={}", env.rewards.cs.scale=10]}
evaluate: [--eval, "linear,circle,semicircle", --states, standing, --starts, "32", --no-robustness, --no-targets]
metrics: [dr, dtheta, dr_dot, vel_error]
