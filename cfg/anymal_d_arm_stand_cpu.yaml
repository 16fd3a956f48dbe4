# The CPU recipe for anymal_d_arm_stand (issue 7): the standing task with settings that make a 90-minute
# run on a 2-core machine learn something. Differences from anymal_d_arm_stand, each because the CPU
# budget is ~0.1 % of the paper's 4096 envs x 50000 iterations:
#   * the arm's weight is compensated (MuJoCo gravcomp): with offset actions an untrained policy otherwise
#     folds the arm onto the torso within 0.5 s and spends its episodes there. MuJoCo's gravcomp lifts each
#     arm body, so the whole robot is ~10 kg lighter on its feet (505 N instead of 605 N); an EE payload keeps
#     its weight (robots/spec.py);
#   * EE goals within 0.5 m of the EE, at most 0.25 m/s: the evaluation's speeds, not the whole 1 m ball;
#   * smaller networks [256, 128] and initial action noise 0.5 (offset actions at these PD gains turn
#     noise 1.0 into arm flailing that hides the tracking rewards);
#   * a sharper, heavier torso-height term (weight 0.5 -> 2.0, s 0.1 -> 0.02): with offset actions a leg
#     held at a = 0 has no spring, so the torso sinks unless the policy pushes; with the paper's term a
#     10 cm sag costs 10 % of a small reward and a policy trained for 45 minutes (model_558 of the first
#     recipe run) lowered the EE by crouching until the height termination (0.25 m) ended the episode;
#   * (version 7, docs/stand_recipe_history.md) the wrist pitch of the default arm pose at -1.0 rad: at
#     q5 = 0 the arm's Jacobian is singular and earlier policies never left it, holding the EE 40 deg off;
#   * (version 7) from iteration 500 the torso-height termination rises from 0.25 m to 0.40 m (by
#     iteration 850), the fine orientation kernel widens (s 0.01 -> 0.05) next to a coarse one (s 0.5), and
#     the torso-height term weighs 4.0: schedules of the curriculum manager, so one command trains it;
#   * (version 9, issue 20: README "Performance") the CPU physics of the full task's recipe (200 Hz x 4
#     substeps, PGS 10 iterations; the paper's 400 Hz x 8 Newton is env.sim.*), critics of [64, 64] and 6
#     epochs: 2.0-2.2x the env steps per second of version 7 (benchmarks/train_throughput.py --compare);
#     with that physics and update version 7's stance sank under the mean action, so: the torso-height
#     termination ramps over iterations 200-500 (v7: 500-850); 0.3 of initial noise on the legs (the arm's
#     0.5; with offset actions leg noise is a random walk of the joint target the policy learns to stand
#     on); the locomotion and contact-schedule advantages weighted 0.5 and 0.25 in the sum (the paper's
#     plain sum gives the contact schedule's small spread the arm's unit weight once the stance is quiet);
#     the fine orientation kernel at weight 8.0 (v7: 4.0; at 4.0 the arm's orientation error grows as the
#     episodes lengthen, 7 deg in the lines at seed 0);
#   * 751 iterations (0..750, 14.9 minutes here): v9's checkpoints improve to 750 (the README's table).
task: {gym_id: AnymalDArmStandCpu-v0, description: "the CPU training recipe of the standing task (arm gravity compensation, nearer goals)"}
base: anymal_d_arm_stand.yaml
env:
  sim:
    num_envs: 512
    timestep: 0.005
    decimation: 4
    solver: pgs
    iterations: 10
  robot:
    arm_gravity_compensation: 1.0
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
