# Version 7 of the walk-and-reach CPU recipe (issue 21), NEXT TO TRAIN: the shipped policy is v6's
# (anymal_d_arm_cpu.yaml, checkpoints/anymal_d_arm_cpu); this file is folded into that one when v7 is shipped.
# v7 = v6 with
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
task: {gym_id: AnymalDArmCpuV7-v0, description: "v7 of the walk-and-reach CPU recipe (in training): v6 with near goals, the paper's torso-rate weight and 200 Hz PGS physics"}
base: anymal_d_arm_cpu.yaml
env:
  sim: {timestep: 0.005, decimation: 4, solver: pgs, iterations: 10}  # issue 20's physics part; the paper's: 0.0025 x 8, newton
  commands:
    ee:
      near_goal_fraction: 0.5
      near_goal_distance: 0.3
  rewards:
    loco:
      terms:
        base_height_fine: {func: base_height_exp, weight: 0.0, params: {s: 0.002}}
        base_lin_vel_xy_fine: {func: base_lin_vel_xy_exp, weight: 0.0, params: {s: 0.01}}
  curriculum:
    reward_changes:  # v6's four changes, and the torso roll/pitch-rate weight
      - {iteration: 1293, term: loco/base_lin_vel_xy_exp, weight: 8.0, params: {s: 0.025}}
      - {iteration: 1293, term: loco/base_ang_vel_z_exp, weight: 4.0, params: {s: 0.025}}
      - {iteration: 1293, term: loco/base_ang_vel_xy_exp, weight: 2.5}
      - {iteration: 3382, term: mani/ee_pos_fine, weight: 4.0}
      - {iteration: 3382, term: mani/ee_orient_fine, weight: 2.0}
      - {iteration: 3382, term: loco/base_height_fine, weight: 2.0}
      - {iteration: 3762, term: loco/base_lin_vel_xy_fine, weight: 4.0}
train:
  # the budget is 6 hours of training wall time (train.py --max_minutes 360); set to the count reached when shipped
  max_iterations: 20000
