# Claim 1 of the paper on the stand recipe (15 min): one critic of the summed reward against one critic per
# reward group (the shipped recipe's), the same schedule otherwise; scored by the protocol (32 random starts).
description: "single vs multi critic on the stand recipe, 15 min each"
minutes: 15
train_args: [--max_iterations, "100000"]  # equal wall time: the recipe's 751-iteration cap (about 15 min here) off
seeds: [1, 2, 3]
variants:
  multi: {task: anymal_d_arm_stand_cpu}
  single: {task: anymal_d_arm_stand_cpu, overrides: [train.algorithm.multi_critic=false, "train.algorithm.group_weights={}"]}
evaluate: [--eval, "linear,circle,semicircle", --states, standing, --starts, "32", --no-robustness, --no-targets]
metrics: [dr, dtheta, dr_dot, vel_error, height_mean]
