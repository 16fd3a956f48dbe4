# The action reference (the paper: q_des = q + a s, offsets from the current joints; the walk-and-reach recipe:
# q_des = q_0 + a s, from the default pose), measured once on the walk-and-reach recipe at equal wall time:
# its first 60 minutes from scratch with either reference for every joint, two seeds each, scored by the protocol.
# From the current joints the arm takes the paper's 0.5 rad scale (the recipe's 1.6-3.1 rad per joint span the
# joint ranges from the default pose; offset from the current joints they would move each joint by up to pi in
# one step) and the initial noise the recipe's rule gives it (0.25 rad / scale = 0.5).
description: "actions offset from the default pose (the recipe) vs the current joints (the paper), walk-and-reach, 60 min"
minutes: 60
seeds: [1, 2]
variants:
  default: {task: anymal_d_arm_cpu}
  current: {task: anymal_d_arm_cpu, overrides: [env.actions.leg_reference=current, env.actions.arm_reference=current,
                                          env.actions.arm_scale=0.5, train.algorithm.init_noise_std=0.5]}
evaluate: [--eval, "linear,circle", --states, "standing,walking", --starts, "32", --no-robustness, --no-targets]
metrics: [dr, dtheta, dr_dot, vel_error, height_mean]
