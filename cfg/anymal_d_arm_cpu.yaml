# The CPU recipe of the paper's whole task, about 6 hours on a 2-core machine: walk on base-velocity commands
# (static walk, +-0.25 m/s and rad/s) while the EE tracks twist commands, one policy, three critics.
# Differs from its base (the paper's task): the CPU recipes' robot (arm weight compensated, wrist bent), every
# action offset from the default pose with one scale per arm joint, 200 Hz x 4 PGS physics, flat ground,
# [256, 128] networks, EE goals near the EE widening in stages, extra EE and torso kernels and reward schedules,
# a critic-only observation group, harder pushes and an action latency, the control frame from iteration 2200.
# Why each setting: docs/experiments/walk_reach_recipe.md; the shipped run: docs/results/walk_and_reach.md.
# These are the settings of iterations 0-5987 (run v7); the stages below then move the policy onto the paper's
# plant and ground: the arm's whole weight on the feet, rough terrain, pushes of up to 0.7 m/s per axis.
task: {gym_id: AnymalDArmCpu-v0, description: "the CPU recipe of the paper's task: walk (static walk) and track EE twists"}
base: base.yaml
env:
  sim:
    num_envs: 512
    # 200 Hz x 4 substeps, PGS 10 iterations (the paper's: 0.0025 x 8, newton)
    timestep: 0.005
    decimation: 4
    solver: pgs
    iterations: 10
  robot:
    arm_gravity_compensation: 1.0
    default_arm_pos: [0.0, 0.0, 1.57, 0.0, -1.0, 0.0]
  actions:
    leg_reference: default
    arm_reference: default
    arm_scale: [3.14, 1.72, 1.57, 3.14, 1.82, 3.14]
  commands:
    ee:
      max_goal_distance: 0.5  # 0.75 from iteration 1300, null (the whole ball) from 1800: curriculum.command_changes
      max_lin_speed: 0.25
      near_goal_fraction: 0.5  # half of the goals within 0.3 m of the EE
      near_goal_distance: 0.3
    base_velocity:
      lin_vel_x: [-0.25, 0.25]
      lin_vel_y: [-0.25, 0.25]
      ang_vel_z: [-0.25, 0.25]
      zero_probability: 0.2  # walking from the start
    gait:
      gait: static_walk
      frequency: 1.0
  observations:
    groups:  # the paper's groups (envs/env_cfg.py) and a critic-only one (train.obs_groups; a mapping given here
      #        replaces the default groups whole)
      policy: {joint_pos_history: {}, projected_gravity: {}, base_lin_vel: {}, base_ang_vel: {}, joint_pos: {},
               joint_vel: {}, actions: {}, base_velocity_command: {}, ee_twist_command: {},
               ee_goal_pose_command: {}, swing_height_command: {}}
      privileged: {feet_contact: {}, feet_friction: {}, feet_air_time: {}, base_wrench: {}, base_push: {},
                   base_mass: {}, ee_wrench: {}, ee_mass: {}}
      critic_task: {ee_waypoint_error: {}, ee_trajectory_phase: {}, ee_pose: {}}
  terrain:
    type: plane
    curriculum: false
  randomization:
    push_lin_vel: 0.5
    push_ang_vel: 0.3
    latency_steps: [0, 1]
  rewards:
    loco:
      terms:
        base_lin_vel_xy_exp: {weight: 4.0, params: {s: 0.05}}
        base_ang_vel_z_exp: {weight: 2.0, params: {s: 0.05}}
        base_ang_vel_xy_exp: {weight: 0.5, params: {s: 0.2}}
        base_height_exp: {weight: 2.0, params: {s: 0.02}}
        # precision kernels of torso height and base velocity (weights from 3382 and 3762: reward_changes)
        base_height_fine: {func: base_height_exp, weight: 0.0, params: {s: 0.002}}
        base_lin_vel_xy_fine: {func: base_lin_vel_xy_exp, weight: 0.0, params: {s: 0.01}}
    mani:
      terms:
        ee_orient_exp: {weight: 4.0, params: {s: 0.05}}
        ee_orient_coarse: {func: ee_orient_exp, weight: 2.0, params: {s: 0.5}}
        ee_pos_mid: {func: ee_pos_exp, weight: 2.0, params: {s: 0.04}}
        ee_pos_coarse: {func: ee_pos_exp, weight: 2.0, params: {s: 0.25}}
        # precision kernels of width 0.03 m and 0.1 rad (weights from 3382: reward_changes), steep where the
        # s 0.005 and 0.05 kernels are flat
        ee_pos_fine: {func: ee_pos_exp, weight: 0.0, params: {s: 0.001}}
        ee_orient_fine: {func: ee_orient_exp, weight: 0.0, params: {s: 0.01}}
        # the arm kept off its stops and inside its action clamp
        arm_joint_limits: {weight: -10.0, params: {soft_ratio: 0.95}}
        action_out_of_range: {weight: -1.0}
  terminations:
    min_base_height: 0.40
  curriculum:
    switch_iteration: 2200
    min_base_height_start: 0.25
    min_base_height_iterations: [300, 600]
    reward_changes:  # from 1293 velocity tracking is a larger and sharper share of the loco advantage
      - {iteration: 1293, term: loco/base_lin_vel_xy_exp, weight: 8.0, params: {s: 0.025}}
      - {iteration: 1293, term: loco/base_ang_vel_z_exp, weight: 4.0, params: {s: 0.025}}
      - {iteration: 1293, term: loco/base_ang_vel_xy_exp, weight: 2.5}  # the paper's torso-rate weight
      - {iteration: 3382, term: mani/ee_pos_fine, weight: 4.0}
      - {iteration: 3382, term: mani/ee_orient_fine, weight: 2.0}
      - {iteration: 3382, term: loco/base_height_fine, weight: 2.0}
      - {iteration: 3762, term: loco/base_lin_vel_xy_fine, weight: 4.0}
    command_changes:
      - {iteration: 1300, command: ee, params: {max_goal_distance: 0.75}}
      - {iteration: 1800, command: ee, params: {max_goal_distance: null}}
train:
  obs_groups: {actor: [policy, privileged], critic: [policy, privileged, critic_task]}
  actor:
    hidden_dims: [256, 128]
  critic:
    hidden_dims: [256, 128]
  algorithm:
    # one initial std per action (arm joints, then the legs): 0.25 rad of joint-space noise on each arm joint
    # (std = 0.25 / arm_scale), 0.5 x 0.75 = 0.375 rad on the legs
    init_noise_std: [0.080, 0.145, 0.159, 0.080, 0.137, 0.080,
                     0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
    entropy_coef: 0.01
  distillation:  # `train.py --distill --teacher <run>`: the student collects with 0.02 on each arm action (0.03-0.06
    #             rad of joint noise at the arm's scales; the default 0.1 would be 0.16-0.31 rad, 3-10x the
    #             teacher's own final noise on the shoulder and wrist) and 0.1 on the legs (0.075 rad)
    init_noise_std: [0.02, 0.02, 0.02, 0.02, 0.02, 0.02,
                     0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
    # the shipped student's later stages (no EE payload, then pushes twice as often) are overrides of its resumes:
    # docs/results/walk_and_reach.md
  # the shipped policy's count: iterations 0-5987, 360 min of training wall time on a 2-core machine
  max_iterations: 5988
  save_interval: 50
stages:  # settings a running env cannot change (envs/tasks.py); each goes on until the next starts
  - name: paper_plant  # the arm carried by the robot (no body gravcomp: 605 N on the feet), the terrain
    #                   curriculum of cfg/base.yaml (flat to 5 cm bumps and 0.12 rad slopes), and a swing-height
    #                   kernel with a slope where the hind feet shuffle (Phi(0.065 m, 0.05) = 0.92, s 0.002: 0.12)
    start_iteration: 5988
    overrides:
      env.robot.arm_gravity_compensation: 0.0
      env.terrain.type: rough
      env.terrain.curriculum: true
      env.rewards.cs.terms.feet_swing_height_fine: {func: feet_swing_height_exp, weight: 1.0, params: {s_height: 0.002}}
      train.max_minutes: 480.0  # the recipe's budget: v7's 360 min and 120 more
  - name: hard_pushes  # once the plant is learned: pushes of U(+-0.7 m/s) per axis (up to 1 m/s) every 3-6 s
    #                   (the evaluation's hardest: 1 m/s every 3 s; U(+-1) per axis made 50-65 % of the episodes end
    #                   in a fall for 200 iterations and stalled the terrain curriculum:
    #                   docs/results/walk_and_reach_plant.md)
    start_iteration: 6200
    overrides:
      env.randomization.push_lin_vel: 0.7
      env.randomization.push_interval_range: [3.0, 6.0]
  - name: push_recovery  # past the 8 h budget (480 min at 7539; this stage's 120 more are over it): the
    #                   evaluation's pushes (1 m/s in a random direction, here every 3-5 s), a standing env's feet
    #                   off the contact schedule for 1 s after a push and off the air-time variance (free to step:
    #                   at 7539 47 of 96 standing runs fell under 1 m/s pushes), an EE velocity kernel against the walking gait's EE shake (the
    #                   protocol's dr_dot: 0.22-0.34 m/s at 7539; the position kernels see a 0.2 m/s shake as 4 mm
    #                   per step), the hind feet's swing kernel twice as heavy (they lift 53-71 % of the command)
    start_iteration: 7540
    overrides:
      env.randomization.push_lin_speed: 1.0
      env.randomization.push_interval_range: [3.0, 5.0]
      env.rewards.cs.terms.feet_contact_schedule.params: {s_force: 1.0, s_height: 0.05, s_slip: 0.01, free_after_push: 1.0}
      env.observations.push_report_s: 1.0  # the critics see the push as long as the feet are free (0.5 before)
      env.rewards.cs.terms.feet_air_time_variance.params: {max_time: 0.5, stepping_only: true}
      env.rewards.cs.terms.feet_swing_height_fine.weight: 2.0
      env.rewards.mani.terms.ee_path_vel_exp: {weight: 2.0, params: {s: 0.01}}
      train.max_minutes: 600.0
  - name: smooth_recovery  # push_recovery's first 711 iterations (47 min) left the standing arm chattering at
    #                      25 Hz (the EE's step flips sign every control step: dr_dot 0.57 m/s on standing lines
    #                      without pushes, 8 starts at 8150; 0.015 at 7539) and 21 of 48 standing runs falling
    #                      under 1 m/s pushes (walking: 0 of 48). The s 0.01 velocity kernel is flat there
    #                      (Phi(0.3 m/s) = 1e-4); a wide one has a slope (s 0.25: Phi(0.57) = 0.27, Phi(0.3) = 0.70,
    #                      Phi(0.1) = 0.96); more standing envs for the standing pushes (20 -> 35 %)
    start_iteration: 8251
    overrides:
      env.rewards.mani.terms.ee_path_vel_coarse: {func: ee_path_vel_exp, weight: 2.0, params: {s: 0.25}}
      env.commands.base_velocity.zero_probability: 0.35
  - name: eval_fall  # at 9487 31 of 96 standing runs still fell under 1 m/s pushes; they dip to a torso height of
    #               0.35-0.46 m before they fall, and training ended such an episode at 0.40 m (the ramp's end)
    #               before the robot could step out of it: from here the termination is the evaluation's fall
    #               (deploy/fall.py: 0.25 m, 1 rad, torso contact)
    start_iteration: 9488
    overrides:
      env.terminations.min_base_height: 0.25
      train.max_minutes: 690.0
  - name: low_noise  # eval_fall's 646 iterations (41 min) left the standing falls under 1 m/s pushes as they were
    #               (8 starts, standing lines: 20/48 at 10133, 22/48 at 9487). What the training acts with: the
    #               arm's noise grew from 0.08-0.14 rad per joint and step (5987) to 0.14-0.20 (9487), and the hind
    #               HFE actions lie beyond the action clamp on 69-74 % of the steps (80-83 % at 5987) with a
    #               noise of 0.61-0.70 rad: there they move nothing, no reward's gradient reaches their mean and
    #               the entropy bonus alone sets their noise; a hip pinned at the clamp's edge cannot swing or
    #               step (`scripts/diagnose_policy.py`, parts 0 and 2). The legs get the arm's out-of-range
    #               penalty, the entropy bonus a tenth
    start_iteration: 10134
    overrides:
      env.rewards.loco.terms.leg_action_out_of_range: {func: action_out_of_range, weight: -1.0, params: {joints: legs}}
      train.algorithm.entropy_coef: 0.001
      train.max_minutes: 705.0
  - name: smooth_arm  # low_noise left the deterministic arm chattering (standing lines dr_dot 0.52 m/s at 11110):
    #                a closed-loop limit cycle of the policy's mean (one step of latency: 0.11 m/s), which the
    #                noisy training actions hide. A squared arm action-rate reward was tried (19 iterations,
    #                dropped): on sampled actions it is ~2 sum_j sigma_j^2, the noise, not the mean's chatter. CAPS'
    #                temporal term (squared) on the mean instead: lambda 5 x sum_arm (mu(o_t) - mu(o_t+1))^2, 0.078 at 11110
    #                (64 envs, 200 stochastic steps; the elbow 0.050 of it)
    start_iteration: 11111
    overrides:
      train.algorithm.smoothness_coef: 5.0
      train.algorithm.smoothness_joints: arm
      train.max_minutes: 765.0
distillation_stages:  # `train.py --distill`: the student's own schedule by its own iterations, over its teacher's
  #                     last stage (the plant, ground and pushes it ended with); the shipped student's sittings
  #                     (docs/results/walk_and_reach.md, "The student's stages"): 150 minutes in all
  - name: student_budget
    start_iteration: 0
    overrides:
      train.max_minutes: 150.0
  - name: no_payload  # the payload's bias on the nominal precision: 25 more minutes without it fixed the student
    start_iteration: 2286
    overrides:
      env.randomization.ee_mass: [0.0, 0.0]
  - name: frequent_pushes  # pushes every 2-4 s (the v7 teacher's: 4-8 s): the student learns recovery only from
    #                        the states it visits
    start_iteration: 3051
    overrides:
      env.randomization.push_interval_range: [2.0, 4.0]
  - name: low_lr
    start_iteration: 4315
    overrides:
      train.distillation.learning_rate: 0.0003
