# The paper's teacher task: walk on base-velocity commands (static walk) while tracking EE twist
# commands, on flat-to-moderately-rough terrain with the terrain curriculum, full domain randomization,
# EE commands in the base frame until iteration 3000, then in the control frame.
base: base.yaml
