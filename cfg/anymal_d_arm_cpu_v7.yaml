# The task name run v7 was trained under (2026-12-21/22): since v7 was shipped this file is anymal_d_arm_cpu.yaml
# itself (v7's changes are folded in there, each explained in its header). It stays a task because the committed
# run (checkpoints/anymal_d_arm_cpu/run), the shipped policy and its student carry this name: `train.py
# --resume` and `play.py` look their task up by it. New runs: `python train.py --task anymal_d_arm_cpu`.
task: {gym_id: AnymalDArmCpuV7-v0, description: "the name the shipped walk-and-reach policy (run v7) was trained under: = anymal_d_arm_cpu"}
base: anymal_d_arm_cpu.yaml
