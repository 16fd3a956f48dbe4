# CPU-scale variant: the robot stands (zero base command, stand gait) on flat ground and tracks EE
# twist commands; same rewards, critics and randomization as the teacher task.
task: {gym_id: AnymalDArmStand-v0, description: "stand on flat ground (zero base command, stand gait) and track EE twists"}
base: base.yaml
env:
  terrain:
    type: plane
  commands:
    base_velocity:
      lin_vel_x: [0.0, 0.0]
      lin_vel_y: [0.0, 0.0]
      ang_vel_z: [0.0, 0.0]
      zero_probability: 1.0
    gait:
      gait: stand
