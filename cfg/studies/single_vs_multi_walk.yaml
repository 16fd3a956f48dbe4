# Claim 1 of the paper at convergence: the walk-and-reach recipe with one critic of the summed reward, trained to
# the shipped teacher's 360 minutes of training wall time on the teacher's plant (its stages after iteration 5988,
# the paper's plant, dropped; no iteration cap: the single critic's iterations are faster), scored by the
# protocol beside the shipped teacher (run v7, seed 0), standing and walking.
description: "single vs multi critic on the walk-and-reach recipe at the shipped teacher's 6 h"
minutes: 360
seeds: [0]
variants:
  multi: {task: anymal_d_arm_cpu_v7, checkpoint: checkpoints/anymal_d_arm_cpu/model.pt}
  single: {task: anymal_d_arm_cpu, overrides: [train.algorithm.multi_critic=false, "stages=[]", train.max_iterations=100000]}
evaluate: [--eval, "linear,circle,semicircle,workspace_sweep,gait_transfer", --states, "standing,walking", --starts, "32",
           --no-robustness, --no-targets]
metrics: [dr, dtheta, dr_dot, vel_error, height_mean]
