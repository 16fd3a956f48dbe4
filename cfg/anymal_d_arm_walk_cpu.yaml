# The decoupled baseline's legs: a locomotion-only policy on the CPU stand recipe's robot (the arm's whole
# weight on the feet, wrist bent). Differs from its base (the paper's task): the arm held at its default pose by its PD
# targets (env.actions.hold_arm) and unobserved, no EE command, loco and cs groups only (two critics), leg actions
# offset from the default pose, a trot at 1.5 Hz on base commands of +-0.5 m/s and rad/s, flat ground, a wider
# velocity kernel, [256, 128] networks and the stand recipe's torso-height terms.
# Why each setting and its results: docs/results/controller_comparison.md.
task: {gym_id: AnymalDArmWalkCpu-v0, description: "legs-only locomotion policy (arm held at its default pose), the decoupled baseline's legs"}
base: base.yaml
env:
  sim:
    num_envs: 512
  robot:
    arm_gravity_compensation: 0.0  # the paper's robot (the shipped legs ran on 1.0)
    default_arm_pos: [0.0, -0.7, 1.4, 0.0, -1.0, 0.0]
  actions:
    hold_arm: true
    leg_reference: default  # the arm (held) stays current: an arm controller's targets pass unclamped
  commands:
    base_velocity:
      lin_vel_x: [-0.5, 0.5]
      lin_vel_y: [-0.5, 0.5]
      ang_vel_z: [-0.5, 0.5]
    gait:
      gait: trot
      frequency: 1.5
  terrain:
    type: plane
    curriculum: false
  observations:
    groups:  # the default groups (envs/env_cfg.py) less the EE commands, joint terms of the legs only (a
      #        mapping given here replaces the default groups whole)
      policy:
        joint_pos_history: {params: {joints: legs}}
        projected_gravity: {}
        base_lin_vel: {}
        base_ang_vel: {}
        joint_pos: {params: {joints: legs}}
        joint_vel: {params: {joints: legs}}
        actions: {params: {joints: legs}}
        base_velocity_command: {}
        swing_height_command: {}
      privileged: {feet_contact: {}, feet_friction: {}, feet_air_time: {}, base_wrench: {}, base_push: {},
                   base_mass: {}, ee_wrench: {}, ee_mass: {}}
  rewards:
    mani: null
    loco:
      terms:
        base_lin_vel_xy_exp: {weight: 4.0, params: {s: 0.25}}
        base_ang_vel_z_exp: {weight: 2.0, params: {s: 0.25}}
        base_ang_vel_xy_exp: {weight: 0.5, params: {s: 0.2}}
        base_height_exp: {weight: 2.0, params: {s: 0.02}}
  terminations:
    min_base_height: 0.40
  curriculum:
    min_base_height_start: 0.25
    min_base_height_iterations: [300, 600]
train:
  actor:
    hidden_dims: [256, 128]
  critic:
    hidden_dims: [256, 128]
  algorithm:
    init_noise_std: 0.5
    entropy_coef: 0.01
  max_iterations: 600
  save_interval: 50
