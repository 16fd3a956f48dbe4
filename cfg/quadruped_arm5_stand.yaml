# The second robot (robots/quadruped_arm5.py): a small quadruped with a 5-DoF arm, standing on flat ground
# and tracking EE twist commands with the teacher task's rewards, critics and observations. It exists to
# prove that a robot is a robot file plus a task file: nothing in envs/, multicritic_ppo/ or deploy/ knows
# it (CI steps, trains, exports and deploys it). Only robot-sized numbers differ from anymal_d_arm_stand.
task: {gym_id: QuadrupedArm5Stand-v0, description: "second robot (5-DoF arm): stand on flat ground and track EE twists"}
base: anymal_d_arm_stand.yaml
env:
  robot:
    name: quadruped_arm5
  commands:
    ee:  # the workspace scaled to this arm (~0.7 m reach from its shoulder)
      sphere_radius: 0.6
      reject_box_min: [-0.4, -0.3, -0.3]
      reject_box_max: [0.4, 0.3, 0.15]
  terminations:
    min_base_height: 0.18  # [m] nominal 0.392
  randomization:
    torso_mass_delta: [-3.0, 3.0]  # [kg] of a 12 kg trunk
    torso_force: 15.0  # [N]
    torso_torque: 6.0  # [N m]
    ee_mass: [0.0, 0.5]  # [kg]
    ee_force: 1.0  # [N]
