env:
  rewards:
    loco:
      terms:
        base_lin_vel_xy_exp:
          weight: 4.0
          func: null
          params: {s: 0.05}
        base_ang_vel_z_exp:
          weight: 2.0
          func: null
          params: {s: 0.05}
        base_height_exp:
          weight: 2.0
          func: null
          params: {s: 0.02}
        base_roll_pitch_exp:
          weight: 0.1
          func: null
          params: {s: 0.1}
        base_lin_vel_z_exp:
          weight: 0.5
          func: null
          params: {s: 0.2}
        base_ang_vel_xy_exp:
          weight: 0.5
          func: null
          params: {s: 0.2}
        is_alive:
          weight: 0.05
          func: null
          params: {}
        is_terminated:
          weight: -400.0
          func: null
          params: {}
        undesired_robot_contacts:
          weight: -1.0
          func: null
          params: {threshold: 1.0}
        leg_action_rate_exp:
          weight: 0.001
          func: null
          params: {s: 0.1}
        leg_torque_exp:
          weight: 1.0e-05
          func: null
          params: {s: 40.0}
        leg_joint_vel_exp:
          weight: 0.0001
          func: null
          params: {s: 4.0}
        base_height_fine:
          weight: 0.0
          func: base_height_exp
          params: {s: 0.002}
        base_lin_vel_xy_fine:
          weight: 0.0
          func: base_lin_vel_xy_exp
          params: {s: 0.01}
        leg_action_out_of_range:
          weight: -1.0
          func: action_out_of_range
          params: {joints: legs}
      scale: 1.0
    mani:
      terms:
        ee_pos_exp:
          weight: 5.0
          func: null
          params: {s: 0.005}
        ee_orient_exp:
          weight: 4.0
          func: null
          params: {s: 0.05}
        undesired_arm_contacts:
          weight: -1.0
          func: null
          params: {threshold: 1.0}
        arm_action_rate_exp:
          weight: 0.1
          func: null
          params: {s: 0.5}
        arm_torque_exp:
          weight: 1.0e-05
          func: null
          params: {s: 40.0}
        arm_joint_vel_exp:
          weight: 0.0001
          func: null
          params: {s: 4.0}
        ee_orient_coarse:
          weight: 2.0
          func: ee_orient_exp
          params: {s: 0.5}
        ee_pos_mid:
          weight: 2.0
          func: ee_pos_exp
          params: {s: 0.04}
        ee_pos_coarse:
          weight: 2.0
          func: ee_pos_exp
          params: {s: 0.25}
        ee_pos_fine:
          weight: 0.0
          func: ee_pos_exp
          params: {s: 0.001}
        ee_orient_fine:
          weight: 0.0
          func: ee_orient_exp
          params: {s: 0.01}
        arm_joint_limits:
          weight: -10.0
          func: null
          params: {soft_ratio: 0.95}
        action_out_of_range:
          weight: -1.0
          func: null
          params: {}
        ee_path_vel_exp:
          weight: 2.0
          func: null
          params: {s: 0.01}
        ee_path_vel_coarse:
          weight: 2.0
          func: ee_path_vel_exp
          params: {s: 0.25}
      scale: 1.0
    cs:
      terms:
        feet_contact_schedule:
          weight: 1.0
          func: null
          params: {free_after_push: 1.0, s_force: 1.0, s_height: 0.05, s_slip: 0.01}
        feet_air_time_variance:
          weight: -1.0
          func: null
          params: {max_time: 0.5, stepping_only: true}
        feet_air_time:
          weight: 0.25
          func: null
          params: {}
        feet_swing_height_fine:
          weight: 2.0
          func: feet_swing_height_exp
          params: {s_height: 0.002}
      scale: 1.0
  sim: {num_envs: 512, backend: mujoco, nthread: 0, decimation: 4, timestep: 0.005, solver: pgs, iterations: 10,
    tolerance: null, episode_length_s: 20.0, seed: 0}
  robot:
    name: anymal_d_arm
    fixed_base: false
    fixed_base_height: 1.0
    arm_gravity_compensation: 0.0
    default_arm_pos: [0.0, 0.0, 1.57, 0.0, -1.0, 0.0]
    init_joint_noise: 0.1
    init_yaw_range: 3.141592653589793
  actions:
    leg_reference: default
    arm_reference: default
    sigma: 1.0
    arm_scale: [3.14, 1.72, 1.57, 3.14, 1.82, 3.14]
    leg_scale: 0.75
    clamp: {}
    latency_steps: 0
    latency_substeps: 0
    hold_arm: false
  commands:
    ee:
      sphere_radius: 1.0
      reject_box_min: [-0.6, -0.45, -0.45]
      reject_box_max: [0.6, 0.45, 0.2]
      min_goal_height: 0.1
      max_goal_distance: 0.5
      near_goal_fraction: 0.5
      near_goal_distance: 0.3
      orientation_perturbation: 0.7853981633974483
      duration_range: [1.0, 5.0]
      max_lin_speed: 0.25
      max_ang_speed: 1.5
      hold_range: [0.5, 2.0]
      local_fraction: 0.3
      max_twist_lin: 5.0
      max_twist_ang: 10.0
      task_frame_height: null
    base_velocity:
      lin_vel_x: [-0.25, 0.25]
      lin_vel_y: [-0.25, 0.25]
      ang_vel_z: [-0.25, 0.25]
      resample_range: [4.0, 8.0]
      zero_probability: 0.35
    gait:
      gait: static_walk
      frequency: 1.0
      swing_height: 0.08
      stand_when_zero_command: true
      gaits:
        static_walk:
          offsets: {LF: 0.0, LH: 0.75, RF: 0.5, RH: 0.25}
          swing_fraction: 0.25
        trot:
          offsets: {LF: 0.0, LH: 0.5, RF: 0.5, RH: 0.0}
          swing_fraction: 0.5
        stand:
          offsets: {LF: 0.0, LH: 0.0, RF: 0.0, RH: 0.0}
          swing_fraction: 0.0
    terms: {}
  observations:
    groups:
      policy:
        joint_pos_history:
          func: null
          params: {}
        projected_gravity:
          func: null
          params: {}
        base_lin_vel:
          func: null
          params: {}
        base_ang_vel:
          func: null
          params: {}
        joint_pos:
          func: null
          params: {}
        joint_vel:
          func: null
          params: {}
        actions:
          func: null
          params: {}
        base_velocity_command:
          func: null
          params: {}
        ee_twist_command:
          func: null
          params: {}
        ee_goal_pose_command:
          func: null
          params: {}
        swing_height_command:
          func: null
          params: {}
      privileged:
        feet_contact:
          func: null
          params: {}
        feet_friction:
          func: null
          params: {}
        feet_air_time:
          func: null
          params: {}
        base_wrench:
          func: null
          params: {}
        base_push:
          func: null
          params: {}
        base_mass:
          func: null
          params: {}
        ee_wrench:
          func: null
          params: {}
        ee_mass:
          func: null
          params: {}
      critic_task:
        ee_waypoint_error:
          func: null
          params: {}
        ee_trajectory_phase:
          func: null
          params: {}
        ee_pose:
          func: null
          params: {}
    history_length: 4
    noise: true
    clean_copy: true
    noise_ranges: {joint_pos_history: 0.01, projected_gravity: 0.01, base_lin_vel: 0.01, base_ang_vel: 0.1, joint_pos: 0.01,
      joint_vel: 0.2}
    noise_scale: 1.0
    push_report_s: 1.0
  terminations:
    terms:
      torso_contact:
        func: null
        params: {}
        time_out: false
      base_tilt:
        func: null
        params: {}
        time_out: false
      base_height:
        func: null
        params: {}
        time_out: false
      time_out:
        func: null
        params: {}
        time_out: true
    torso_contact: true
    max_roll_pitch: 1.0
    min_base_height: 0.25
    contact_force: 1.0
  randomization:
    enabled: true
    terms:
      foot_friction:
        mode: reset
        func: null
        params: {}
        interval_range_s: null
      ee_payload:
        mode: reset
        func: null
        params: {}
        interval_range_s: null
      torso_mass:
        mode: reset
        func: null
        params: {}
        interval_range_s: null
      torso_wrench:
        mode: step
        func: TorsoWrench
        params: {}
        interval_range_s: null
      ee_force:
        mode: step
        func: EeForce
        params: {}
        interval_range_s: null
      push:
        mode: interval
        func: null
        params: {}
        interval_range_s: null
      action_latency:
        mode: post_reset
        func: ActionLatency
        params: {}
        interval_range_s: null
    foot_friction: [0.5, 1.2]
    foot_dynamic_friction: [0.3, 1.2]
    torso_mass_delta: [-10.0, 10.0]
    ee_mass: [0.0, 0.0]
    ee_mass_zero_prob: 0.0
    torso_force: 50.0
    torso_torque: 20.0
    ee_force: 3.0
    wrench_on_range: [1.0, 3.0]
    wrench_off_range: [1.0, 5.0]
    push_lin_vel: 0.7
    push_ang_vel: 0.3
    push_lin_speed: 1.0
    push_interval_range: [2.0, 4.0]
    latency_steps: [0, 1]
  terrain: {type: rough, num_levels: 5, num_tiles: 6, tile_size: 8.0, resolution: 0.1, max_bump_height: 0.05, max_slope: 0.12,
    curriculum: true, init_max_level: 0, promote_error: 0.1, demote_error: 0.2, fixed_level: null}
  curriculum:
    command_frame: curriculum
    switch_iteration: 2200
    mixture_fraction: 0.5
    min_base_height_start: 0.25
    min_base_height_iterations: [300, 600]
    reward_changes:
    - iteration: 1293
      term: loco/base_lin_vel_xy_exp
      weight: 8.0
      params: {s: 0.025}
    - iteration: 1293
      term: loco/base_ang_vel_z_exp
      weight: 4.0
      params: {s: 0.025}
    - iteration: 1293
      term: loco/base_ang_vel_xy_exp
      weight: 2.5
      params: {}
    - iteration: 3382
      term: mani/ee_pos_fine
      weight: 4.0
      params: {}
    - iteration: 3382
      term: mani/ee_orient_fine
      weight: 2.0
      params: {}
    - iteration: 3382
      term: loco/base_height_fine
      weight: 2.0
      params: {}
    - iteration: 3762
      term: loco/base_lin_vel_xy_fine
      weight: 4.0
      params: {}
    command_changes:
    - iteration: 1300
      command: ee
      params: {max_goal_distance: 0.75}
    - iteration: 1800
      command: ee
      params: {max_goal_distance: null}
train:
  num_steps_per_env: 24
  max_iterations: 5988
  save_interval: 50
  max_minutes: 150.0
  seed: 0
  device: cpu
  torch_threads: 0
  collect_torch_threads: 1
  actor:
    hidden_dims: [256, 128]
    activation: elu
    obs_normalization: true
  critic:
    hidden_dims: [256, 128]
    activation: elu
    obs_normalization: true
  algorithm:
    multi_critic: true
    batched_critics: false
    learning_rate: 0.0003
    schedule: adaptive
    desired_kl: 0.01
    entropy_coef: 0.001
    value_loss_coef: 1.0
    clip_param: 0.2
    use_clipped_value_loss: true
    num_learning_epochs: 8
    num_mini_batches: 4
    gamma: 0.99
    lam: 0.95
    max_grad_norm: 1.0
    clip_critics_separately: false
    init_noise_std: [0.08, 0.145, 0.159, 0.08, 0.137, 0.08, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5,
      0.5]
    group_weights: {}
    smoothness_coef: 5.0
    smoothness_joints: arm
  distillation:
    learning_rate: 0.001
    num_learning_epochs: 8
    gradient_length: 16
    loss_type: mse
    max_grad_norm: null
    student_obs: [policy]
    teacher_obs: [policy_clean, privileged]
    init_noise_std: [0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
      0.1]
    loss_weights: null
  obs_groups:
    actor: [policy, privileged]
    critic: [policy, privileged, critic_task]
  logger: tensorboard
  init_checkpoint: null
  init_action_std: null
stages:
- name: paper_plant
  start_iteration: 5988
  overrides:
    env.robot.arm_gravity_compensation: 0.0
    env.terrain.type: rough
    env.terrain.curriculum: true
    env.rewards.cs.terms.feet_swing_height_fine:
      func: feet_swing_height_exp
      weight: 1.0
      params: {s_height: 0.002}
    train.max_minutes: 480.0
- name: hard_pushes
  start_iteration: 6200
  overrides:
    env.randomization.push_lin_vel: 0.7
    env.randomization.push_interval_range: [3.0, 6.0]
- name: push_recovery
  start_iteration: 7540
  overrides:
    env.randomization.push_lin_speed: 1.0
    env.randomization.push_interval_range: [3.0, 5.0]
    env.rewards.cs.terms.feet_contact_schedule.params: {s_force: 1.0, s_height: 0.05, s_slip: 0.01, free_after_push: 1.0}
    env.observations.push_report_s: 1.0
    env.rewards.cs.terms.feet_air_time_variance.params: {max_time: 0.5, stepping_only: true}
    env.rewards.cs.terms.feet_swing_height_fine.weight: 2.0
    env.rewards.mani.terms.ee_path_vel_exp:
      weight: 2.0
      params: {s: 0.01}
    train.max_minutes: 600.0
- name: smooth_recovery
  start_iteration: 8251
  overrides:
    env.rewards.mani.terms.ee_path_vel_coarse:
      func: ee_path_vel_exp
      weight: 2.0
      params: {s: 0.25}
    env.commands.base_velocity.zero_probability: 0.35
- name: eval_fall
  start_iteration: 9488
  overrides: {env.terminations.min_base_height: 0.25, train.max_minutes: 690.0}
- name: low_noise
  start_iteration: 10134
  overrides:
    env.rewards.loco.terms.leg_action_out_of_range:
      func: action_out_of_range
      weight: -1.0
      params: {joints: legs}
    train.algorithm.entropy_coef: 0.001
    train.max_minutes: 705.0
- name: smooth_arm
  start_iteration: 11111
  overrides: {train.algorithm.smoothness_coef: 5.0, train.algorithm.smoothness_joints: arm, train.max_minutes: 765.0}
distillation_stages:
- name: student_budget
  start_iteration: 0
  overrides: {train.max_minutes: 150.0}
- name: no_payload
  start_iteration: 2286
  overrides:
    env.randomization.ee_mass: [0.0, 0.0]
- name: frequent_pushes
  start_iteration: 3051
  overrides:
    env.randomization.push_interval_range: [2.0, 4.0]
- name: low_lr
  start_iteration: 4315
  overrides: {train.distillation.learning_rate: 0.0003}
