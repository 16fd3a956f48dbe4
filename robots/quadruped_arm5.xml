<!--
  A small quadruped with a 5-DoF arm: the second robot of this repository, made to differ from
  anymal_d_arm in every number the MDP could silently assume (link lengths ~0.7x, ~27 kg instead of ~62 kg,
  an arm of five joints, other joint names, limits and gains). Primitive geoms; inertias are estimates from
  the shapes. Not a model of any real robot.

  Conventions (as anymal_d_arm): base frame x forward, y left, z up; feet LF, LH, RF, RH; per leg HAA, HFE, KFE;
  qpos = [base pos (3), base quat (4), arm (5), legs (12)] in actuator order; arm joints shoulder_yaw z,
  shoulder_pitch y, elbow_pitch y, wrist_pitch y, wrist_roll z (arm pointing up at q = 0); site "ee" at the
  flange. Contacts: 1 = ground, 2 = arm, as in anymal_d_arm.xml.
-->
<mujoco model="quadruped_arm5">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.0025" integrator="implicitfast" cone="elliptic" impratio="100" jacobian="sparse"/>
  <size memory="2M"/>

  <default>
    <geom contype="0" conaffinity="0" condim="3" rgba="0.7 0.75 0.7 1"/>
    <default class="collision_body">
      <geom contype="0" conaffinity="3" rgba="0.2 0.6 0.3 1"/>
    </default>
    <default class="collision_foot">
      <geom type="sphere" size="0.022" contype="0" conaffinity="3" priority="1" friction="0.8 0.005 0.0001"
            rgba="0.1 0.1 0.1 1"/>
    </default>
    <default class="collision_arm">
      <geom contype="2" conaffinity="1" rgba="0.8 0.6 0.2 1"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
    <default class="leg_drive">
      <joint armature="0.005"/>
      <position kp="40" kv="1" forcerange="-40 40" inheritrange="1"/>
    </default>
    <default class="arm_drive_large">
      <joint armature="0.01"/>
      <position kp="50" kv="2.5" forcerange="-30 30" inheritrange="1"/>
    </default>
    <default class="arm_drive_small">
      <joint armature="0.01"/>
      <position kp="30" kv="1.5" forcerange="-15 15" inheritrange="1"/>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512" rgb1="0.3 0.35 0.4" rgb2="0.2 0.25 0.3"/>
    <material name="grid" texture="grid" texrepeat="2 2" texuniform="true"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="0" friction="1 0.005 0.0001"/>

    <body name="trunk" pos="0 0 0.45">
      <freejoint name="trunk"/>
      <inertial pos="-0.01 0 -0.005" mass="12.0" diaginertia="0.06 0.3 0.32"/>
      <geom name="trunk" class="collision_body" type="box" size="0.3 0.06 0.085" pos="0 0 0.01"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <!-- centre of the EE goal-sampling sphere: the shoulder-pitch joint at q = 0 -->
      <site name="shoulder" pos="0.1 0 0.215" size="0.01"/>

      <body name="arm_base" pos="0.1 0 0.095">
        <inertial pos="0 0 0.04" mass="0.8" diaginertia="0.0012 0.0012 0.001"/>
        <geom class="visual" type="cylinder" size="0.04 0.04" pos="0 0 0.04"/>
        <body name="shoulder_link" pos="0 0 0.085">
          <joint name="shoulder_yaw" axis="0 0 1" range="-3.0 3.0" class="arm_drive_large"/>
          <inertial pos="0 0 0.015" mass="1.2" diaginertia="0.002 0.002 0.0015"/>
          <geom class="visual" type="cylinder" size="0.04 0.035" pos="0 0 0.035" zaxis="0 1 0"/>
          <body name="upper_arm" pos="0 0 0.035">
            <joint name="shoulder_pitch" axis="0 1 0" range="-1.6 1.6" class="arm_drive_large"/>
            <inertial pos="0 0 0.15" mass="0.9" diaginertia="0.007 0.007 0.0004"/>
            <geom name="upper_arm" class="collision_arm" type="capsule" size="0.03" fromto="0 0 0.045 0 0 0.26"/>
            <body name="forearm" pos="0 0 0.3">
              <joint name="elbow_pitch" axis="0 1 0" range="0 2.8" class="arm_drive_large"/>
              <inertial pos="0 0 0.14" mass="0.6" diaginertia="0.004 0.004 0.0002"/>
              <geom name="forearm" class="collision_arm" type="capsule" size="0.025" fromto="0 0 0.04 0 0 0.25"/>
              <body name="wrist" pos="0 0 0.28">
                <joint name="wrist_pitch" axis="0 1 0" range="-1.8 1.8" class="arm_drive_small"/>
                <inertial pos="0 0 0.04" mass="0.4" diaginertia="0.0004 0.0004 0.0002"/>
                <geom name="wrist" class="collision_arm" type="capsule" size="0.025" fromto="0 0 0.02 0 0 0.07"/>
                <body name="flange" pos="0 0 0.08">
                  <joint name="wrist_roll" axis="0 0 1" range="-3.0 3.0" class="arm_drive_small"/>
                  <inertial pos="0 0 0.004" mass="0.05" diaginertia="0.00002 0.00002 0.00003"/>
                  <geom class="visual" type="cylinder" size="0.03 0.004" pos="0 0 0.004" rgba="0.9 0.2 0.2 1"/>
                  <site name="ee" pos="0 0 0.01" size="0.01"/>
                  <body name="ee_payload" pos="0 0 0.01">
                    <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- LF: sx +1, sy +1 -->
      <body name="LF_HIP" pos="0.21 0.076 0">
        <joint name="LF_HAA" axis="1 0 0" range="-0.6 0.5" class="leg_drive"/>
        <inertial pos="0.024 0.002 0" mass="0.25" diaginertia="0.00022 0.00018 0.00018"/>
        <geom class="visual" type="cylinder" size="0.035 0.025" pos="0.024 0.002 0" zaxis="1 0 0"/>
        <body name="LF_THIGH" pos="0.048 0.004 0">
          <joint name="LF_HFE" axis="0 1 0" range="-6.28 6.28" class="leg_drive"/>
          <inertial pos="0 0.063 -0.1" mass="2.0" diaginertia="0.0165 0.0165 0.002"/>
          <geom name="LF_THIGH" class="collision_body" type="capsule" size="0.028" fromto="0 0.063 -0.014 0 0.126 -0.186"/>
          <body name="LF_SHANK" pos="0 0.126 -0.2">
            <joint name="LF_KFE" axis="0 1 0" range="-6.28 6.28" class="leg_drive"/>
            <inertial pos="0.028 0.004 -0.1" mass="0.4" diaginertia="0.0022 0.0022 0.0001"/>
            <geom name="LF_SHANK" class="collision_body" type="capsule" size="0.021" fromto="0 0 0 0.049 0.007 -0.177"/>
            <geom name="LF_FOOT" class="collision_foot" pos="0.07 0.01 -0.253"/>
            <site name="LF_FOOT" pos="0.07 0.0156 -0.275" size="0.008"/>
          </body>
        </body>
      </body>
      <!-- LH: sx -1, sy +1 -->
      <body name="LH_HIP" pos="-0.21 0.076 0">
        <joint name="LH_HAA" axis="1 0 0" range="-0.6 0.5" class="leg_drive"/>
        <inertial pos="-0.024 0.002 0" mass="0.25" diaginertia="0.00022 0.00018 0.00018"/>
        <geom class="visual" type="cylinder" size="0.035 0.025" pos="-0.024 0.002 0" zaxis="1 0 0"/>
        <body name="LH_THIGH" pos="-0.048 0.004 0">
          <joint name="LH_HFE" axis="0 1 0" range="-6.28 6.28" class="leg_drive"/>
          <inertial pos="0 0.063 -0.1" mass="2.0" diaginertia="0.0165 0.0165 0.002"/>
          <geom name="LH_THIGH" class="collision_body" type="capsule" size="0.028" fromto="0 0.063 -0.014 0 0.126 -0.186"/>
          <body name="LH_SHANK" pos="0 0.126 -0.2">
            <joint name="LH_KFE" axis="0 1 0" range="-6.28 6.28" class="leg_drive"/>
            <inertial pos="-0.028 0.004 -0.1" mass="0.4" diaginertia="0.0022 0.0022 0.0001"/>
            <geom name="LH_SHANK" class="collision_body" type="capsule" size="0.021" fromto="0 0 0 -0.049 0.007 -0.177"/>
            <geom name="LH_FOOT" class="collision_foot" pos="-0.07 0.01 -0.253"/>
            <site name="LH_FOOT" pos="-0.07 0.0156 -0.275" size="0.008"/>
          </body>
        </body>
      </body>
      <!-- RF: sx +1, sy -1 -->
      <body name="RF_HIP" pos="0.21 -0.076 0">
        <joint name="RF_HAA" axis="1 0 0" range="-0.5 0.6" class="leg_drive"/>
        <inertial pos="0.024 -0.002 0" mass="0.25" diaginertia="0.00022 0.00018 0.00018"/>
        <geom class="visual" type="cylinder" size="0.035 0.025" pos="0.024 -0.002 0" zaxis="1 0 0"/>
        <body name="RF_THIGH" pos="0.048 -0.004 0">
          <joint name="RF_HFE" axis="0 1 0" range="-6.28 6.28" class="leg_drive"/>
          <inertial pos="0 -0.063 -0.1" mass="2.0" diaginertia="0.0165 0.0165 0.002"/>
          <geom name="RF_THIGH" class="collision_body" type="capsule" size="0.028" fromto="0 -0.063 -0.014 0 -0.126 -0.186"/>
          <body name="RF_SHANK" pos="0 -0.126 -0.2">
            <joint name="RF_KFE" axis="0 1 0" range="-6.28 6.28" class="leg_drive"/>
            <inertial pos="0.028 -0.004 -0.1" mass="0.4" diaginertia="0.0022 0.0022 0.0001"/>
            <geom name="RF_SHANK" class="collision_body" type="capsule" size="0.021" fromto="0 0 0 0.049 -0.007 -0.177"/>
            <geom name="RF_FOOT" class="collision_foot" pos="0.07 -0.01 -0.253"/>
            <site name="RF_FOOT" pos="0.07 -0.0156 -0.275" size="0.008"/>
          </body>
        </body>
      </body>
      <!-- RH: sx -1, sy -1 -->
      <body name="RH_HIP" pos="-0.21 -0.076 0">
        <joint name="RH_HAA" axis="1 0 0" range="-0.5 0.6" class="leg_drive"/>
        <inertial pos="-0.024 -0.002 0" mass="0.25" diaginertia="0.00022 0.00018 0.00018"/>
        <geom class="visual" type="cylinder" size="0.035 0.025" pos="-0.024 -0.002 0" zaxis="1 0 0"/>
        <body name="RH_THIGH" pos="-0.048 -0.004 0">
          <joint name="RH_HFE" axis="0 1 0" range="-6.28 6.28" class="leg_drive"/>
          <inertial pos="0 -0.063 -0.1" mass="2.0" diaginertia="0.0165 0.0165 0.002"/>
          <geom name="RH_THIGH" class="collision_body" type="capsule" size="0.028" fromto="0 -0.063 -0.014 0 -0.126 -0.186"/>
          <body name="RH_SHANK" pos="0 -0.126 -0.2">
            <joint name="RH_KFE" axis="0 1 0" range="-6.28 6.28" class="leg_drive"/>
            <inertial pos="-0.028 -0.004 -0.1" mass="0.4" diaginertia="0.0022 0.0022 0.0001"/>
            <geom name="RH_SHANK" class="collision_body" type="capsule" size="0.021" fromto="0 0 0 -0.049 -0.007 -0.177"/>
            <geom name="RH_FOOT" class="collision_foot" pos="-0.07 -0.01 -0.253"/>
            <site name="RH_FOOT" pos="-0.07 -0.0156 -0.275" size="0.008"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- actuator order = action order: arm (5), then LF, LH, RF, RH x (HAA, HFE, KFE) -->
  <actuator>
    <position name="shoulder_yaw" joint="shoulder_yaw" class="arm_drive_large"/>
    <position name="shoulder_pitch" joint="shoulder_pitch" class="arm_drive_large"/>
    <position name="elbow_pitch" joint="elbow_pitch" class="arm_drive_large"/>
    <position name="wrist_pitch" joint="wrist_pitch" class="arm_drive_small"/>
    <position name="wrist_roll" joint="wrist_roll" class="arm_drive_small"/>
    <position name="LF_HAA" joint="LF_HAA" class="leg_drive"/>
    <position name="LF_HFE" joint="LF_HFE" class="leg_drive"/>
    <position name="LF_KFE" joint="LF_KFE" class="leg_drive"/>
    <position name="LH_HAA" joint="LH_HAA" class="leg_drive"/>
    <position name="LH_HFE" joint="LH_HFE" class="leg_drive"/>
    <position name="LH_KFE" joint="LH_KFE" class="leg_drive"/>
    <position name="RF_HAA" joint="RF_HAA" class="leg_drive"/>
    <position name="RF_HFE" joint="RF_HFE" class="leg_drive"/>
    <position name="RF_KFE" joint="RF_KFE" class="leg_drive"/>
    <position name="RH_HAA" joint="RH_HAA" class="leg_drive"/>
    <position name="RH_HFE" joint="RH_HFE" class="leg_drive"/>
    <position name="RH_KFE" joint="RH_KFE" class="leg_drive"/>
  </actuator>

  <sensor>
    <contact name="LF_FOOT_contact" geom1="LF_FOOT" reduce="netforce" data="found force"/>
    <contact name="LH_FOOT_contact" geom1="LH_FOOT" reduce="netforce" data="found force"/>
    <contact name="RF_FOOT_contact" geom1="RF_FOOT" reduce="netforce" data="found force"/>
    <contact name="RH_FOOT_contact" geom1="RH_FOOT" reduce="netforce" data="found force"/>
    <contact name="trunk_contact" body1="trunk" body2="world" reduce="netforce" data="found force"/>
    <contact name="LF_THIGH_contact" body1="LF_THIGH" body2="world" reduce="netforce" data="found force"/>
    <contact name="LH_THIGH_contact" body1="LH_THIGH" body2="world" reduce="netforce" data="found force"/>
    <contact name="RF_THIGH_contact" body1="RF_THIGH" body2="world" reduce="netforce" data="found force"/>
    <contact name="RH_THIGH_contact" body1="RH_THIGH" body2="world" reduce="netforce" data="found force"/>
    <contact name="LF_SHANK_contact" geom1="LF_SHANK" body2="world" reduce="netforce" data="found force"/>
    <contact name="LH_SHANK_contact" geom1="LH_SHANK" body2="world" reduce="netforce" data="found force"/>
    <contact name="RF_SHANK_contact" geom1="RF_SHANK" body2="world" reduce="netforce" data="found force"/>
    <contact name="RH_SHANK_contact" geom1="RH_SHANK" body2="world" reduce="netforce" data="found force"/>
    <contact name="upper_arm_contact" body1="upper_arm" reduce="netforce" data="found force"/>
    <contact name="forearm_contact" body1="forearm" reduce="netforce" data="found force"/>
    <contact name="wrist_contact" body1="wrist" reduce="netforce" data="found force"/>
    <framelinvel name="LF_FOOT_linvel" objtype="site" objname="LF_FOOT"/>
    <framelinvel name="LH_FOOT_linvel" objtype="site" objname="LH_FOOT"/>
    <framelinvel name="RF_FOOT_linvel" objtype="site" objname="RF_FOOT"/>
    <framelinvel name="RH_FOOT_linvel" objtype="site" objname="RH_FOOT"/>
    <framelinvel name="ee_linvel" objtype="site" objname="ee"/>
    <frameangvel name="ee_angvel" objtype="site" objname="ee"/>
  </sensor>
</mujoco>
