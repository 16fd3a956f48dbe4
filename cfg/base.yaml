# The paper's teacher task (docs/design.md). Every env setting not written here takes its default from the
# typed schema (envs/env_cfg.py, one documented field each); `python train.py --task T --print-config`
# prints the merged result. Task files are short diffs over this file (`base: base.yaml`).
env:
  # Reward groups, one critic each (docs/design.md, "Reward groups"; paper table 5).
  # Step reward = weight * scale * value * dt.
  # Phi(v, s) = exp(-|v|^2 / s); `s` is the table's second argument.
  rewards:
    loco:
      scale: 1.0
      terms:
        base_lin_vel_xy_exp:      {weight: 2.0, params: {s: 0.1}}
        base_ang_vel_z_exp:       {weight: 2.0, params: {s: 0.05}}
        base_height_exp:          {weight: 0.5, params: {s: 0.1}}
        base_roll_pitch_exp:      {weight: 0.1, params: {s: 0.1}}
        base_lin_vel_z_exp:       {weight: 0.5, params: {s: 0.2}}
        base_ang_vel_xy_exp:      {weight: 2.5, params: {s: 0.2}}
        is_alive:                 {weight: 0.05}
        is_terminated:            {weight: -400.0}
        undesired_robot_contacts: {weight: -1.0, params: {threshold: 1.0}}
        leg_action_rate_exp:      {weight: 0.001, params: {s: 0.1}}
        leg_torque_exp:           {weight: 1.0e-5, params: {s: 40.0}}
        leg_joint_vel_exp:        {weight: 1.0e-4, params: {s: 4.0}}
    mani:
      scale: 1.0
      terms:
        ee_pos_exp:               {weight: 5.0, params: {s: 0.005}}
        ee_orient_exp:            {weight: 4.0, params: {s: 0.01}}
        undesired_arm_contacts:   {weight: -1.0, params: {threshold: 1.0}}
        arm_action_rate_exp:      {weight: 0.1, params: {s: 0.5}}
        arm_torque_exp:           {weight: 1.0e-5, params: {s: 40.0}}
        arm_joint_vel_exp:        {weight: 1.0e-4, params: {s: 4.0}}
    cs:
      scale: 1.0
      terms:
        feet_contact_schedule:    {weight: 1.0, params: {s_force: 1.0, s_height: 0.05, s_slip: 0.01}}
        # the paper prints +1.0; the term is a variance, i.e. a penalty (docs/design.md, "Reward groups")
        feet_air_time_variance:   {weight: -1.0, params: {max_time: 0.5}}
        feet_air_time:            {weight: 0.25}
