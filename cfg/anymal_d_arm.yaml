# The paper's teacher task: walk on base-velocity commands (static walk) while tracking EE twist
# commands, on flat-to-moderately-rough terrain with the terrain curriculum, full domain randomization,
# EE commands in the base frame until iteration 3000, then in the control frame.
task: {gym_id: AnymalDArm-v0, description: "the paper's teacher task: walk and track EE twists on rough terrain"}
base: base.yaml
