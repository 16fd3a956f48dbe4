# Claim 5 of the paper: a policy trained on the static walk trots when a trot is commanded, the contact-schedule
# critic being what makes it transfer. Each foot's peak swing height against the commanded (swing_ratio, per
# foot: envs/eval/report.py) and its contact timing against the schedule (contact_match: the share of steps on
# the schedule) under the trained gait (linear, walking) and the commanded trot (gait_transfer), for
# the shipped teacher (multi-critic) and the converged single-critic run of single_vs_multi_walk (shared).
description: "each foot's swing under the trained static walk and a commanded trot, single vs multi critic"
minutes: 360
seeds: [0]
variants:
  multi: {task: anymal_d_arm_cpu_v7, checkpoint: checkpoints/anymal_d_arm_cpu/model.pt}
  single: {task: anymal_d_arm_cpu, overrides: [train.algorithm.multi_critic=false, "stages=[]", train.max_iterations=100000]}
evaluate: [--eval, "linear,gait_transfer", --states, walking, --starts, "32", --no-robustness, --no-targets]
metrics: [swing_ratio.LF, swing_ratio.LH, swing_ratio.RF, swing_ratio.RH, contact_match.LF, contact_match.LH,
          contact_match.RF, contact_match.RH, vel_error, dr]
