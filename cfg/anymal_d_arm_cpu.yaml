# The CPU recipe of the paper's whole task (issue 21): walk on base-velocity commands with the static-walk gait
# while the EE tracks twist commands along trajectories to goals in the 1 m ball at the shoulder, EE commands
# in the base frame first and in the control frame after the switch, full domain randomization plus what the
# hardware does (action latency, harder pushes). One policy, three critics (loco, mani, cs).
# Version 7 (run v7, the shipped policy: checkpoints/anymal_d_arm_cpu): v6 with
#   * NEAR GOALS: half of the EE goals drawn uniformly within 0.3 m of the EE (env.commands.ee.near_goal_fraction;
#     the other half as before, within max_goal_distance and, from iteration 1800, anywhere in the 1 m ball).
#     Under its own training commands (`python scripts/diagnose_policy.py --checkpoint
#     checkpoints/anymal_d_arm_cpu/model.pt --parts 2 --train-envs 128 --train-seconds 40`: the deterministic
#     policy, steps 0.5 s or more into a hold) v6 at 3599 has the EE within 50 mm of the goal on 9.2 % of them and
#     within 20 mm on 0.8 % (median 236 mm); the 37 % with a goal behind the shoulder (x < 0 in T) never within
#     50 mm (median 619 mm), the 50 % with a goal 0.8-1 m from the shoulder on 5.8 % (median 307
#     mm). The evaluation's paths are short moves near the arm's default pose, where the fine kernels have
#     their slope, and training all but never visits that: the standing rows miss by a static offset of
#     25-44 mm (README "What the missed rows are made of"). The near goals put half of the training there;
#   * the torso roll/pitch-rate term at the paper's weight 2.5 from iteration 1293 (with the velocity change):
#     v6 walks with its torso rocking at 0.68 rad/s RMS (a 4 Hz shake of the EE); a 255-iteration probe from
#     3599 at 2.5 cut that by 12 % and the training falls from 14.3 % to 9.6 % of episodes;
#   * issue 20's PHYSICS settings (200 Hz x 4 substeps, PGS 10 iterations; control stays at 50 Hz) with v6's update
#     ([256, 128] critics, 8 epochs). Run v7a (2026-12-21, 846 iterations, logs only) had all of issue 20's CPU
#     settings (the physics and [128, 128] critics, 5 epochs): at iteration 800 its EE position beat the shipped
#     v6's (standing lines dr 0.028 m, 12 runs) but it stood rolled by -0.34 rad at a torso height of 0.43 m with
#     its EE orientation off by 24.5 deg. Two one-seed probes on anymal_d_arm_cpu split the settings (README "Run
#     v7"): v6 + all CPU settings (v6cand, 402 iterations) tilted, crouched and pushed the arm on its limits the same
#     way, v6 + the physics part only (physonly, 187 iterations) kept v6's posture, so the update part is the suspect
#     and v7 takes the physics part only (~1.3-1.5x v6's iterations per hour);
#   * a TORSO-HEIGHT precision kernel (loco/base_height_fine, s 0.002, weight 2.0) from iteration 3382 with the EE
#     fine kernels, added before sitting 2's second part (at 2741): the quick pass at 2196 had the torso at 0.475 m
#     standing (nominal 0.538, the protocol's band 0.05 m), where v6's s 0.02 kernel is at 0.82 of its peak and
#     nearly flat; the s 0.002 kernel has ~4x its slope 30 mm from the nominal height;
#   * a BASE-VELOCITY precision kernel (loco/base_lin_vel_xy_fine, s 0.01, weight 4.0) from iteration 3762, added at
#     3761 in sitting 2: v7's training base velocity error stayed at 0.12-0.13 m/s over 3382-3760 (v6 0.082-0.085
#     at the same iterations; the quick pass at 2196: 0.107 m/s walking, target 0.08). With it the loco reward's
#     slope in the error is ~1.5x at 0.125 m/s and ~1.9x at 0.08 m/s.
# Version 6 (run v6): v5 WALKING FROM THE START, AND A THIRD POSITION KERNEL. Run v5 (below) stood until
# iteration 251: at 602 its EE orientation tracked (waypoint dtheta 6.9 deg mean; v4 96) but its legs did not
# step in 350 iterations of walking commands (v_x 0.00 for 0.2 m/s, no foot unloaded), as v4's had not in 378;
# every run that walked from iteration 0 (v1-v3) stepped by iteration 150. And its EE settled 0.25 m from the
# waypoints (v4 0.04): between the paper's kernel exp(-e^2 / 0.005) (0.13 at 0.1 m, 0 at 0.2 m) and the coarse
# one of s 0.25 (0.85 at 0.2 m) the position reward is flat from 0.1 to 0.3 m, where the orientation kernel of
# s 0.05 is steep: the arm traded position for orientation. The kernel ladder now has s 0.005, 0.04, 0.25 m^2
# (widths 0.07, 0.2, 0.5 m), as orientation has 0.05 and 0.5 rad^2.
# Version 5 (run v5): v4 with ONE INITIAL EXPLORATION NOISE PER JOINT. v4 drew every action with std 0.5 and
# the arm's actions are scaled by up to 3.14 rad (below), so its arm explored with 0.8-1.6 rad of joint noise:
# the wrist's std never came down (0.44-0.48 at iteration 978), no orientation kernel could tell one wrist
# action from another, and the forearm and wrist ended parked on their stops and clamp (orientation untracked,
# waypoint dtheta 96 deg mean). v5 starts each arm joint at 0.25 rad (train.algorithm.init_noise_std) and
# keeps the two penalties v4 added at iteration 577 from the start. And walking from iteration 251, not 600:
# v4's legs, standing for 600 iterations, had lowered their action std from 0.5 to 0.07-0.33 and did not
# step in the 378 iterations of walking commands that followed; v5's arm tracked at 251 (training errors
# 0.18 m / 0.25 rad, v4 0.20 m / 0.72 rad) with the legs' std still at 0.3-0.4 (the run stopped at 250 and
# resumed with this change).
# Version 4 (run v4): THE ARM FIRST. Run v3 (this file at commit 9ec6e64) trained arm and legs together; its
# legs learned to walk by swinging the arm as a counterweight -- under the evaluation protocol at iteration
# 3130 the EE swings +-0.15 m at the gait's frequency while walking and tracks no path (dr 0.64-0.80 m
# standing and walking; README "The walk-and-reach recipe"). With an EE far from its waypoint the tracking
# kernels are ~0 and a swing costs the arm nothing; an arm that already tracks loses most of its reward by
# swinging. So: iterations 0-599 stand still (every base command zero, the stand gait) and reach goals within
# 0.5 m (the stand recipe's skill), then walk (v6 walks from the start again).
# Differences of this version from the paper's task (anymal_d_arm), each for the ~6 hours of a 2-core machine:
#   * the robot of the CPU recipes (anymal_d_arm_stand_cpu): the arm's weight compensated;
#   * every action offsets the DEFAULT pose (env.actions.leg_reference / arm_reference: default): with the
#     paper's offsets from the current joints the action is a torque and exploration a random walk -- three
#     legs-only runs stood still (README "The decoupled baseline's legs"), and run v1 of this recipe (the arm
#     from its current joints, scale 0.5) held arm joints 3, 5 and 6 on a joint limit 78-95 % of the time at
#     iteration 150 (waypoint error 0.44 m) where run v2 (offsets from the default pose) touched none;
#   * the arm's action box (q_0 +- s, within the limits) sized to the workspace: the default arm pose in the
#     middle of the shoulder and elbow ranges (shoulder flexion 0, elbow 1.57 rad: the EE in front), the wrist
#     bent away from its singularity (-1.0 rad: at 0 the forearm and wrist rotation axes align; run v4a, with
#     0, lost orientation tracking from iteration 330 on, README), and one scale per joint covering its range
#     (3.14, 1.72, 1.57, 3.14, 1.82, 3.14 rad). Runs v2 and v3 offset the CPU robot's upward-pointing pose
#     (0, -0.7, 1.4, 0, -1, 0) by +-1 rad: that box holds 4.3 % of the whole-ball goals (8.0 % in position
#     alone; this box 72.0 % (73.7 %), the arm's joint limits 73.7 % (75.3 %); `python scripts/reachability.py
#     --goals 300 --restarts 2`, README) and not the evaluation's paths;
#   * the paper's +-0.25 m/s and rad/s base commands with 20 % zero commands from the start (v4 and v5 stood
#     first); velocity kernels of s 0.05 (standing still at a 0.25
#     command keeps exp(-0.0625 / 0.05) = 29 % of the tracking reward, at s 0.25 78 %: run v3 walked 0.10 m/s
#     for 0.3 with s 0.25 at iteration 1953 and 0.24 m/s 900 iterations after the change to s 0.05); from
#     iteration 1293 (run v6 walked 0.08 m/s for 0.2 there, its EE tracking) twice the weights and s 0.025;
#   * flat ground (the evaluation's), no terrain curriculum: rough ground costs ~1.3x physics time per step;
#   * EE goals within 0.5 m of the EE (the stand recipe's), within 0.75 m from iteration 1300, anywhere in the
#     whole 1 m ball from iteration 1800 (run v2 went to the whole ball at iteration 300 and its waypoint
#     error grew from 0.19 m to 0.5 m), at most 0.25 m/s along the trajectory (the evaluation's speeds); the
#     fine orientation kernel widened (s 0.01 -> 0.05) beside a coarse one (s 0.5), the stand recipe's late
#     settings, from the start;
#   * the command-frame switch (base -> control frame) at iteration 2200 instead of 3000;
#   * pushes of up to 0.5 m/s (the paper's 0.2), an action latency of 0 or 1 control step per episode;
#   * [256, 128] networks, entropy bonus 0.01 (the legs recipe's), initial action noise 0.5 on the legs;
#   * the torso-height termination rising from 0.25 m to 0.40 m over iterations 300-600;
#   * EE position kernels 2.0 x Phi(e_r, 0.04) and 2.0 x Phi(e_r, 0.25) beside the paper's Phi(e_r, 0.005), from
#     the start: at a lag of 0.3 m exp(-e^2 / 0.005) and its gradient are 0 (run v2 added the coarse one only at
#     iteration 1525; v6 the middle one);
#   * the critics read a group the actor does not (critic_task: the unsaturated waypoint error, the
#     trajectory's phase, the EE pose; envs/mdp/observations.py): the mani return depends on them, the
#     actor's observations saturate the twist at a 0.1 m lag and hold no phase.
task: {gym_id: AnymalDArmCpu-v0, description: "the CPU recipe of the paper's task: walk (static walk) and track EE twists"}
base: base.yaml
env:
  sim:
    num_envs: 512
    # issue 20's physics part (v7): 200 Hz x 4 substeps, PGS 10 iterations; the paper's 0.0025 x 8, newton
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
      near_goal_fraction: 0.5  # v7: half of the goals within 0.3 m of the EE (header)
      near_goal_distance: 0.3
    base_velocity:
      lin_vel_x: [-0.25, 0.25]
      lin_vel_y: [-0.25, 0.25]
      ang_vel_z: [-0.25, 0.25]
      zero_probability: 0.2  # walking from the start (v4: standing until 600, v5 until 251; header)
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
        # v7's precision kernels of torso height and base velocity (weights from 3382 and 3762: reward_changes)
        base_height_fine: {func: base_height_exp, weight: 0.0, params: {s: 0.002}}
        base_lin_vel_xy_fine: {func: base_lin_vel_xy_exp, weight: 0.0, params: {s: 0.01}}
    mani:
      terms:
        ee_orient_exp: {weight: 4.0, params: {s: 0.05}}
        ee_orient_coarse: {func: ee_orient_exp, weight: 2.0, params: {s: 0.5}}
        ee_pos_mid: {func: ee_pos_exp, weight: 2.0, params: {s: 0.04}}
        ee_pos_coarse: {func: ee_pos_exp, weight: 2.0, params: {s: 0.25}}
        # the precision stage (fine-tune from iteration 3382, curriculum.reward_changes): kernels of width 0.03 m
        # and 0.1 rad, where the protocol's standing errors (0.039 m / 7.4 deg at 3381) sit on the flat tops of
        # the s 0.005 and 0.05 kernels (0.73 and 0.72 of their peaks)
        ee_pos_fine: {func: ee_pos_exp, weight: 0.0, params: {s: 0.001}}
        ee_orient_fine: {func: ee_orient_exp, weight: 0.0, params: {s: 0.01}}
        # the arm kept off its stops and inside its action clamp (run v4 needed both from iteration 577)
        arm_joint_limits: {weight: -10.0, params: {soft_ratio: 0.95}}
        action_out_of_range: {weight: -1.0}
  terminations:
    min_base_height: 0.40
  curriculum:
    switch_iteration: 2200
    min_base_height_start: 0.25
    min_base_height_iterations: [300, 600]
    reward_changes:  # run v6 walked at 0.08 m/s for 0.2 at 1292 (training error 0.13 m/s, flat since 800, standing
      #               still scores ~0.15): velocity tracking a larger and sharper share of the loco advantage
      - {iteration: 1293, term: loco/base_lin_vel_xy_exp, weight: 8.0, params: {s: 0.025}}
      - {iteration: 1293, term: loco/base_ang_vel_z_exp, weight: 4.0, params: {s: 0.025}}
      - {iteration: 1293, term: loco/base_ang_vel_xy_exp, weight: 2.5}  # v7: the paper's torso-rate weight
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
    # (std = 0.25 / arm_scale), 0.5 x 0.75 = 0.375 rad on the legs. Run v4 (0.5 on every action) started the arm
    # with 0.8-1.6 rad of noise; the wrist's never came down (0.44-0.48 at iteration 978) and the wrist ended
    # parked on its stops, orientation untracked
    init_noise_std: [0.080, 0.145, 0.159, 0.080, 0.137, 0.080,
                     0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
    entropy_coef: 0.01
  distillation:  # `train.py --distill --teacher <v6>`: the student collects with 0.02 on each arm action (0.03-0.06
    #             rad of joint noise at the arm's scales; the default 0.1 would be 0.16-0.31 rad, 3-10x the
    #             teacher's own final noise on the shoulder and wrist) and 0.1 on the legs (0.075 rad)
    init_noise_std: [0.02, 0.02, 0.02, 0.02, 0.02, 0.02,
                     0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
    # the shipped student: 70 min with this file's randomization, then 25 more with no EE payload (`--resume <it>
    # --max_minutes 95 "env.randomization.ee_mass=[0.0, 0.0]"`): distilled with the payload it held the arm as for
    # ~1.5 kg whatever it carried (1.63x the teacher's position error); without it 1.06x, but 10/192 falls under
    # 0.5 m/s pushes every 3 s; then with pushes twice as often (also "env.randomization.push_interval_range=[2.0,
    # 4.0]", --max_minutes 130, and 20 more at train.distillation.learning_rate=0.0003, --max_minutes 150):
    # 2/192 falls, 1.01x (README)
  # run v7, the shipped policy: iterations 0-5987 in 360 min of training wall time (train.py --max_minutes 360,
  # four sittings on this 2-core machine; README "Run v7"); this trains the same count, 5988 iterations
  max_iterations: 5988
  save_interval: 50
