# The task name the shipped walk-and-reach policy (run v7) and its student were trained under: the same task as
# anymal_d_arm_cpu, kept so that their checkpoints resume and evaluate under their task
# (`train.py --resume` and `play.py` look a task up by its name). New runs: `--task anymal_d_arm_cpu`.
task: {gym_id: AnymalDArmCpuV7-v0, description: "the name the shipped walk-and-reach policy (run v7) was trained under: = anymal_d_arm_cpu"}
base: anymal_d_arm_cpu.yaml
