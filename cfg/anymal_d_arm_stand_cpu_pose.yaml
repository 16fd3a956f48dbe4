# The pose-command variant of the standing CPU recipe (the twist-vs-pose study: docs/results/claims.md): the
# policy observes the pose its EE is to reach at the next control step (``ee_waypoint_pose_command``, in the
# command frame) in place of the twist command toward it, so it gets no velocity feed-forward and must work out
# the error from its joints; the goal pose, the rewards (which compare the EE with that same waypoint; no
# reward term reads the twist) and everything else are the twist recipe's. Policy input: 156 (twist: 155).
task: {gym_id: AnymalDArmStandCpuPose-v0, description: "the standing CPU recipe observing the next waypoint pose instead of the twist command"}
base: anymal_d_arm_stand_cpu.yaml
env:
  observations:
    groups:  # the paper's groups (envs/env_cfg.py) with the waypoint pose in the twist's place
      policy: {joint_pos_history: {}, projected_gravity: {}, base_lin_vel: {}, base_ang_vel: {}, joint_pos: {},
               joint_vel: {}, actions: {}, base_velocity_command: {}, ee_waypoint_pose_command: {},
               ee_goal_pose_command: {}, swing_height_command: {}}
      privileged: {feet_contact: {}, feet_friction: {}, feet_air_time: {}, base_wrench: {}, base_push: {},
                   base_mass: {}, ee_wrench: {}, ee_mass: {}}
