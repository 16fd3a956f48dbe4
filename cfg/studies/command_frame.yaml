# Claim 3 of the paper: the command-frame curriculum (base frame, then control frame) against the control frame
# only and the 50 % mixture, on the walk-and-reach recipe where the base moves; its schedule shortened to 90
# minutes of training with the switch at iteration 500 (the shipped recipe's is at 2200 of 5988), equal wall
# time; scored on walking suites (the evaluation commands in the control frame) and the chicken head.
description: "base->control frame curriculum vs control only vs 50 % mixture, walk-and-reach, 90 min"
minutes: 90
seeds: [1, 2]
variants:
  curriculum: {task: anymal_d_arm_cpu, overrides: [env.curriculum.command_frame=curriculum, env.curriculum.switch_iteration=500]}
  control: {task: anymal_d_arm_cpu, overrides: [env.curriculum.command_frame=control]}
  mixture: {task: anymal_d_arm_cpu, overrides: [env.curriculum.command_frame=mixture]}
evaluate: [--eval, "linear,circle,chicken_head", --states, walking, --starts, "32", --no-robustness, --no-targets]
metrics: [dr, dtheta, dr_dot, vel_error]
