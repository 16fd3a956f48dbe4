# Sanity task: the torso is welded 1 m above flat ground, only the arm matters. The legs still take
# actions (same 18-d interface), and the EE task frame sits at the torso height. Only the manipulation
# group is kept: the locomotion and contact-schedule rewards are constant for a welded torso, and a
# constant group's normalised advantage would be pure critic noise of unit variance.
task: {gym_id: AnymalDArmFixed-v0, description: "torso fixed in the air, arm only: a fast sanity task"}
base: base.yaml
# The arm's weight is compensated (MuJoCo gravcomp): with offset actions an untrained policy would otherwise
# fold the arm onto the torso within 0.5 s and spend its episodes there, and a CPU-minute run learns
# nothing about tracking. Smaller networks and a smaller initial action noise make it a fast sanity check.
env:
  sim:
    num_envs: 256
  rewards:
    loco: null
    cs: null
  robot:
    fixed_base: true
    fixed_base_height: 1.0
    arm_gravity_compensation: 1.0
  randomization:
    # no EE payload: the sanity task compensates the arm's weight, and a payload's weight is never compensated
    # (robots/spec.py); up to 1.8 kg at the EE fold an untrained arm much as its own weight would
    ee_mass: [0.0, 0.0]
  terrain:
    type: plane
  commands:
    ee:
      task_frame_height: 1.0
    base_velocity:
      lin_vel_x: [0.0, 0.0]
      lin_vel_y: [0.0, 0.0]
      ang_vel_z: [0.0, 0.0]
      zero_probability: 1.0
    gait:
      gait: stand
train:
  actor:
    hidden_dims: [256, 128]
  critic:
    hidden_dims: [256, 128]
  algorithm:
    init_noise_std: 0.5
  max_iterations: 300
