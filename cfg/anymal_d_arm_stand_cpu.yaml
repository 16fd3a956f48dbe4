# The CPU recipe for anymal_d_arm_stand (issue 7): the standing task with settings that make a 90-minute
# run on a 2-core machine learn something. Differences from anymal_d_arm_stand, each because the CPU
# budget is ~0.1 % of the paper's 4096 envs x 50000 iterations:
#   * the arm's weight is compensated by its drives (MuJoCo gravcomp): with offset actions an untrained
#     policy otherwise folds the arm onto the torso within 0.5 s and spends its episodes there;
#   * EE goals within 0.5 m of the EE, at most 0.25 m/s: the evaluation's speeds, not the whole 1 m ball;
#   * smaller networks [256, 128] and initial action noise 0.5 (offset actions at these PD gains turn
#     noise 1.0 into arm flailing that hides the tracking rewards);
#   * a sharper, heavier torso-height term (weight 0.5 -> 2.0, s 0.1 -> 0.02): with offset actions a leg
#     held at a = 0 has no spring, so the torso sinks unless the policy pushes; with the paper's term a
#     10 cm sag costs 10 % of a small reward and a policy trained for 45 minutes (model_558 of the first
#     recipe run) lowered the EE by crouching until the height termination (0.25 m) ended the episode.
base: anymal_d_arm_stand.yaml
env:
  sim:
    num_envs: 512
  robot:
    arm_gravity_compensation: 1.0
  commands:
    ee:
      max_goal_distance: 0.5
      max_lin_speed: 0.25
  rewards:
    loco:
      terms:
        base_height_exp: {weight: 2.0, params: {s: 0.02}}
train:
  actor:
    hidden_dims: [256, 128]
  critic:
    hidden_dims: [256, 128]
  algorithm:
    init_noise_std: 0.5
  max_iterations: 3000
  save_interval: 50
