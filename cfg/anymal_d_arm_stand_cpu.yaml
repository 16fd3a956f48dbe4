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
#     recipe run) lowered the EE by crouching until the height termination (0.25 m) ended the episode;
#   * a default arm pose with the wrist pitch at -1.0 rad instead of 0: at q5 = 0 the axes of q4 and q6 line
#     up (the arm Jacobian loses rank), a policy drifts along q4 = -q6 at no cost and cannot turn the EE
#     about the lost axis without first leaving the singularity; policies trained from q5 = 0 kept their
#     wrist there and tracked the orientation to only 35-50 deg (README, "Results on the CPU");
#   * the torso-height termination as a curriculum: 0.25 m until iteration 500 (a policy that must stand
#     tall from the start never learns to reach down), then rising linearly to 0.40 m by iteration 850
#     (ends the slow crouch of the reaching policy).
base: anymal_d_arm_stand.yaml
env:
  sim:
    num_envs: 512
  robot:
    arm_gravity_compensation: 1.0
    default_arm_pos: [0.0, -0.7, 1.4, 0.0, -1.0, 0.0]
  commands:
    ee:
      max_goal_distance: 0.5
      max_lin_speed: 0.25
  terminations:
    min_base_height: 0.40
  curriculum:
    min_base_height_start: 0.25
    min_base_height_iterations: [500, 850]
    # from iteration 500, when the policy reaches: orientation shaping (a coarse kernel on, the paper's kernel
    # widened 0.01 -> 0.05) and a heavier torso-height term (2 -> 4) while the height termination rises
    reward_changes:
      - {iteration: 500, term: mani/ee_orient_exp, params: {s: 0.05}}
      - {iteration: 500, term: mani/ee_orient_coarse, weight: 2.0}
      - {iteration: 500, term: loco/base_height_exp, weight: 4.0}
  rewards:
    loco:
      terms:
        base_height_exp: {weight: 2.0, params: {s: 0.02}}
    mani:
      terms:
        # Phi(dtheta, 0.5): a gradient out to ~90 deg, where the paper's Phi(dtheta, 0.01) is flat beyond
        # ~15 deg (not in the paper; off until the schedule above switches it on)
        ee_orient_coarse: {func: ee_orient_exp, weight: 0.0, params: {s: 0.5}}
train:
  actor:
    hidden_dims: [256, 128]
  critic:
    hidden_dims: [256, 128]
  algorithm:
    init_noise_std: 0.5
  max_iterations: 3000
  save_interval: 50
