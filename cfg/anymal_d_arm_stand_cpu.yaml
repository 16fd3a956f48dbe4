# The CPU recipe of the standing task (version 9), 751 iterations in about 15 minutes on a 2-core machine.
# Differs from its base (anymal_d_arm_stand): the wrist bent away from its singularity, EE goals within 0.5 m of the EE at most 0.25 m/s, 200 Hz x 4 PGS physics, [256, 128] actor and
# [64, 64] critics with 6 epochs, a sharper torso-height term, a torso-height termination ramped over iterations
# 200-500, 0.3 of initial noise on the legs, the loco and cs advantages weighted 0.5 and 0.25, a heavier fine
# orientation kernel and reward schedules from iteration 500.
# Why each setting: docs/experiments/stand_recipe_versions.md; the shipped run: docs/results/stand.md.
task: {gym_id: AnymalDArmStandCpu-v0, description: "the CPU training recipe of the standing task (nearer goals, cheaper physics)"}
base: anymal_d_arm_stand.yaml
env:
  sim:
    num_envs: 512
    timestep: 0.005
    decimation: 4
    solver: pgs
    iterations: 10
  robot:
    arm_gravity_compensation: 0.0  # the paper's robot: the feet carry the arm (the shipped v9 ran on 1.0)
    default_arm_pos: [0.0, -0.7, 1.4, 0.0, -1.0, 0.0]
  commands:
    ee:
      max_goal_distance: 0.5
      max_lin_speed: 0.25
  rewards:
    loco:
      terms:
        base_height_exp: {weight: 2.0, params: {s: 0.02}}
    mani:
      terms:
        ee_orient_exp: {weight: 8.0, params: {s: 0.01}}  # s 0.05 from iteration 500
        ee_orient_coarse: {func: ee_orient_exp, weight: 0.0, params: {s: 0.5}}  # weight 2.0 from iteration 500
  terminations:
    min_base_height: 0.40
  curriculum:
    min_base_height_start: 0.25
    min_base_height_iterations: [200, 500]
    reward_changes:
      - {iteration: 500, term: mani/ee_orient_exp, params: {s: 0.05}}
      - {iteration: 500, term: mani/ee_orient_coarse, weight: 2.0}
      - {iteration: 500, term: loco/base_height_exp, weight: 4.0}
train:
  actor:
    hidden_dims: [256, 128]
  critic:
    hidden_dims: [64, 64]
  algorithm:
    num_learning_epochs: 6
    init_noise_std: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5,  # the arm's six, then the twelve legs'
                     0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3]
    group_weights: {loco: 0.5, cs: 0.25}  # the paper's plain sum: {}
  max_iterations: 751  # iterations 0..750: the shipped model_750.pt
  save_interval: 50
