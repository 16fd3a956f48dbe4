env:
  rewards:
    loco:
      terms:
        base_lin_vel_xy_exp:
          weight: 2.0
          func: null
          params: {s: 0.1}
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
          weight: 2.5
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
      scale: 5.0
    mani:
      terms:
        ee_pos_exp:
          weight: 5.0
          func: null
          params: {s: 0.005}
        ee_orient_exp:
          weight: 8.0
          func: null
          params: {s: 0.01}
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
          weight: 0.0
          func: ee_orient_exp
          params: {s: 0.5}
      scale: 1.0
    cs:
      terms:
        feet_contact_schedule:
          weight: 1.0
          func: null
          params: {s_force: 1.0, s_height: 0.05, s_slip: 0.01}
        feet_air_time_variance:
          weight: -1.0
          func: null
          params: {max_time: 0.5}
        feet_air_time:
          weight: 0.25
          func: null
          params: {}
      scale: 1.0
  sim: {num_envs: 512, backend: mujoco, nthread: 0, decimation: 4, timestep: 0.005, solver: pgs, iterations: 10,
    tolerance: null, episode_length_s: 20.0, seed: 3}
  robot:
    name: anymal_d_arm
    fixed_base: false
    fixed_base_height: 1.0
    arm_gravity_compensation: 0.0
    default_arm_pos: [0.0, -0.7, 1.4, 0.0, -1.0, 0.0]
    init_joint_noise: 0.1
    init_yaw_range: 3.141592653589793
  actions: {leg_reference: current, arm_reference: current, sigma: 1.0, arm_scale: 0.5, leg_scale: 0.75, latency_steps: 0,
    latency_substeps: 0, hold_arm: false}
  commands:
    ee:
      sphere_radius: 1.0
      reject_box_min: [-0.6, -0.45, -0.45]
      reject_box_max: [0.6, 0.45, 0.2]
      min_goal_height: 0.1
      max_goal_distance: 0.5
      near_goal_fraction: 0.0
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
      lin_vel_x: [0.0, 0.0]
      lin_vel_y: [0.0, 0.0]
      ang_vel_z: [0.0, 0.0]
      resample_range: [4.0, 8.0]
      zero_probability: 1.0
    gait:
      gait: stand
      frequency: 0.8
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
    history_length: 4
    noise: false
    clean_copy: false
    noise_ranges: {joint_pos_history: 0.01, projected_gravity: 0.01, base_lin_vel: 0.01, base_ang_vel: 0.1, joint_pos: 0.01,
      joint_vel: 0.2}
    noise_scale: 1.0
    push_report_s: 0.5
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
    min_base_height: 0.4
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
    ee_mass: [0.0, 1.8]
    ee_mass_zero_prob: 0.0
    torso_force: 50.0
    torso_torque: 20.0
    ee_force: 3.0
    wrench_on_range: [1.0, 3.0]
    wrench_off_range: [1.0, 5.0]
    push_lin_vel: 0.2
    push_ang_vel: 0.2
    push_lin_speed: null
    push_interval_range: [4.0, 8.0]
    latency_steps: null
  terrain: {type: plane, num_levels: 5, num_tiles: 6, tile_size: 8.0, resolution: 0.1, max_bump_height: 0.05, max_slope: 0.12,
    curriculum: true, init_max_level: 0, promote_error: 0.1, demote_error: 0.2, fixed_level: null}
  curriculum:
    command_frame: curriculum
    switch_iteration: 3000
    mixture_fraction: 0.5
    min_base_height_start: 0.25
    min_base_height_iterations: [200, 500]
    reward_changes:
    - iteration: 500
      term: mani/ee_orient_exp
      weight: null
      params: {s: 0.05}
    - iteration: 500
      term: mani/ee_orient_coarse
      weight: 2.0
      params: {}
    - iteration: 500
      term: loco/base_height_exp
      weight: 4.0
      params: {}
    command_changes: []
train:
  num_steps_per_env: 24
  max_iterations: 100000
  save_interval: 50
  max_minutes: 15.0
  seed: 3
  device: cpu
  torch_threads: 0
  collect_torch_threads: 1
  actor:
    hidden_dims: [256, 128]
    activation: elu
    obs_normalization: true
  critic:
    hidden_dims: [64, 64]
    activation: elu
    obs_normalization: true
  algorithm:
    multi_critic: true
    batched_critics: false
    learning_rate: 0.0003
    schedule: adaptive
    desired_kl: 0.01
    entropy_coef: 0.002
    value_loss_coef: 1.0
    clip_param: 0.2
    use_clipped_value_loss: true
    num_learning_epochs: 6
    num_mini_batches: 4
    gamma: 0.99
    lam: 0.95
    max_grad_norm: 1.0
    clip_critics_separately: false
    init_noise_std: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3]
    group_weights: {loco: 0.5, cs: 0.25}
  distillation:
    learning_rate: 0.001
    num_learning_epochs: 8
    gradient_length: 16
    loss_type: mse
    max_grad_norm: null
    student_obs: [policy]
    teacher_obs: [policy_clean, privileged]
    init_noise_std: 0.1
    loss_weights: null
  obs_groups:
    actor: [policy, privileged]
    critic: [policy, privileged]
  logger: tensorboard
  init_checkpoint: null
  init_action_std: null
stages: []
distillation_stages: []
