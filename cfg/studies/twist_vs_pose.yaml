# Claim 4 of the paper: twist commands against pose commands. The stand recipe (15 min) observing the twist
# toward the next waypoint (the paper's) or the waypoint's pose itself (cfg/anymal_d_arm_stand_cpu_pose.yaml):
# tracking error, velocity error and the EE's smoothness (ee_jerk, deploy/metrics.py) on lines, circles and
# the workspace sweep, standing, 32 random starts per path.
description: "twist vs pose commands: the stand recipe observing the twist or the next waypoint's pose"
minutes: 15
train_args: [--max_iterations, "100000"]  # equal wall time: the recipe's 751-iteration cap (about 15 min here) off
seeds: [1, 2, 3]
variants:
  multi: {task: anymal_d_arm_stand_cpu}
  pose: {task: anymal_d_arm_stand_cpu_pose}
evaluate: [--eval, "linear,circle,workspace_sweep", --states, standing, --starts, "32", --no-robustness,
           --no-targets]
metrics: [dr, dtheta, dr_dot, dtheta_dot, ee_jerk]
