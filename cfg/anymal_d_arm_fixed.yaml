# Sanity task: the torso is welded 1 m above flat ground, only the arm matters. The legs still take
# actions (same 18-d interface), and the EE task frame sits at the torso height. Only the manipulation
# group is kept: the locomotion and contact-schedule rewards are constant for a welded torso, and a
# constant group's normalised advantage would be pure critic noise of unit variance.
base: base.yaml
env:
  rewards:
    loco: null
    cs: null
  robot:
    fixed_base: true
    fixed_base_height: 1.0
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
