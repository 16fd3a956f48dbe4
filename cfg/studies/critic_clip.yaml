# What claim 2's orientation drop under a scaled group would come from: rsl-rl clips all critics' gradients
# together (Critics/clip_coef, Critics/grad_norm_<group> in every run's logs), so a critic whose loss grows
# shrinks the others' steps. The multi-critic stand recipe at x1 and with the locomotion group x5 (both shared
# with reward_scales), each also with every critic clipped alone (train.algorithm.clip_critics_separately).
description: "the joint gradient clip of the critics vs one per critic, x1 and loco x5, stand recipe"
minutes: 15
train_args: [--max_iterations, "100000"]  # equal wall time: the recipe's 751-iteration cap off
seeds: [1, 2, 3]
variants:
  multi: {task: anymal_d_arm_stand_cpu}
  multi_loco_x5: {task: anymal_d_arm_stand_cpu, overrides: [env.rewards.loco.scale=5]}
  multi_sepclip: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.clip_critics_separately=true]}
  multi_loco_x5_sepclip: {task: anymal_d_arm_stand_cpu, overrides: [env.rewards.loco.scale=5, train.algorithm.clip_critics_separately=true]}
evaluate: [--eval, "linear,circle,semicircle", --states, standing, --starts, "32", --no-robustness, --no-targets]
metrics: [dr, dtheta, dr_dot, vel_error]
