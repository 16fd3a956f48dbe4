<!--
  ANYmal-D-like quadruped with a DynaArm-like 6-DoF arm, written for this repository with primitive geoms.

  Facts (positions, masses, limits, gains) follow the public ANYmal D URDF and Duatic DynaArm
  description); link inertias and centres of mass that the facts do not give are estimates from primitive
  shapes (solid cylinders / rods of the link's length) and are marked "estimate".

  Conventions
    * base frame: x forward, y left, z up; leg order LF, LH, RF, RH; per leg HAA, HFE, KFE.
    * qpos = [base pos (3), base quat w x y z (4), arm (6), LF (3), LH (3), RF (3), RH (3)]:
      the arm is the torso's first child so that qpos[7:] is in actuator (= action) order.
    * arm joints: shoulder_rotation z, shoulder_flexion y, elbow_flexion y, forearm_rotation z,
      wrist_flexion y, wrist_rotation z (axes of the parent frame at q = 0, arm pointing up).
    * site "ee": the flange frame; z along the tool (outwards), x the EE "down" axis of the goal orientations
      (docs/design.md, "EE trajectories").
  Contacts (contype / conaffinity bits): 1 = ground, 2 = arm.
    ground      contype 1 conaffinity 0
    torso, legs contype 0 conaffinity 3   (touch the ground and the arm)
    arm links   contype 2 conaffinity 1   (touch the ground; torso/legs via their conaffinity bit 2)
  so there are no torso-leg, leg-leg or arm-arm pairs. Visual-only geoms have contype = conaffinity = 0.
-->
<mujoco model="anymal_d_arm">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <!-- sparse Jacobian: ~30% faster constraint solve than "auto" (dense) for this model -->
  <option timestep="0.0025" integrator="implicitfast" cone="elliptic" impratio="100" jacobian="sparse"/>
  <size memory="2M"/>

  <default>
    <geom contype="0" conaffinity="0" condim="3" rgba="0.75 0.75 0.78 1"/>
    <default class="collision_body">
      <geom contype="0" conaffinity="3" rgba="0.85 0.45 0.1 1"/>
    </default>
    <default class="collision_foot">
      <geom type="sphere" size="0.031455" contype="0" conaffinity="3" priority="1" friction="0.8 0.005 0.0001"
            rgba="0.1 0.1 0.1 1"/>
    </default>
    <default class="collision_arm">
      <geom contype="2" conaffinity="1" rgba="0.2 0.3 0.8 1"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
    <default class="leg_drive">
      <joint armature="0.0"/>
      <position kp="80" kv="2" forcerange="-80 80" inheritrange="1"/>
    </default>
    <default class="arm_drive_large">
      <joint armature="0.02"/>
      <position kp="100" kv="5" forcerange="-80 80" inheritrange="1"/>
    </default>
    <default class="arm_drive_small">
      <joint armature="0.02"/>
      <position kp="100" kv="5" forcerange="-60 60" inheritrange="1"/>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512" rgb1="0.3 0.35 0.4" rgb2="0.2 0.25 0.3"/>
    <material name="grid" texture="grid" texrepeat="2 2" texuniform="true"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="0" friction="1 0.005 0.0001"/>

    <body name="base" pos="0 0 0.62">
      <freejoint name="base"/>
      <!-- torso incl. the 4 HAA drives: 26.36 kg -->
      <inertial pos="-0.0164 0.0007 -0.0120" mass="26.36" diaginertia="0.252 1.468 1.534"/>
      <geom name="torso" class="collision_body" type="box" size="0.447 0.08075 0.128" pos="0 0 0.016"/>
      <geom name="haa_drive_LF" class="collision_body" type="cylinder" size="0.089 0.074" pos="0.2353 0.08075 0" zaxis="1 0 0"/>
      <geom name="haa_drive_LH" class="collision_body" type="cylinder" size="0.089 0.074" pos="-0.2353 0.08075 0" zaxis="1 0 0"/>
      <geom name="haa_drive_RF" class="collision_body" type="cylinder" size="0.089 0.074" pos="0.2353 -0.08075 0" zaxis="1 0 0"/>
      <geom name="haa_drive_RH" class="collision_body" type="cylinder" size="0.089 0.074" pos="-0.2353 -0.08075 0" zaxis="1 0 0"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <!-- centre of the EE goal-sampling sphere: the shoulder-flexion joint at q = 0 (mount + 0.1575 z) -->
      <site name="shoulder" pos="0.1425 0 0.3015" size="0.01"/>

      <!-- ========================= DynaArm (mount estimated on the torso top) ========================= -->
      <body name="arm_base" pos="0.1425 0 0.144">
        <!-- 1.94 kg; estimate: cylinder r 0.06, h 0.11 -->
        <inertial pos="0 0 0.05" mass="1.94" diaginertia="0.0037 0.0037 0.0035"/>
        <geom class="visual" type="cylinder" size="0.06 0.055" pos="0 0 0.055"/>
        <body name="shoulder" pos="0 0 0.1105">
          <joint name="shoulder_rotation" axis="0 0 1" range="-4.31 4.31" class="arm_drive_large"/>
          <!-- 2.825 kg; estimate -->
          <inertial pos="0 0 0.025" mass="2.825" diaginertia="0.006 0.006 0.005"/>
          <geom class="visual" type="cylinder" size="0.055 0.05" pos="0 0 0.047" zaxis="0 1 0"/>
          <body name="upper_arm" pos="0 0 0.047">
            <joint name="shoulder_flexion" axis="0 1 0" range="-1.72 1.72" class="arm_drive_large"/>
            <!-- 2.120 kg; estimate: rod of 0.4127 m, r 0.04 -->
            <inertial pos="0 0 0.2" mass="2.120" diaginertia="0.031 0.031 0.0017"/>
            <geom name="upper_arm" class="collision_arm" type="capsule" size="0.045" fromto="0 0 0.06 0 0 0.37"/>
            <body name="elbow" pos="0 0 0.4127">
              <joint name="elbow_flexion" axis="0 1 0" range="0 3.09" class="arm_drive_large"/>
              <!-- 0.823 kg; estimate -->
              <inertial pos="0.05 0 0.015" mass="0.823" diaginertia="0.001 0.001 0.001"/>
              <geom name="elbow" class="collision_arm" type="capsule" size="0.04" fromto="0 0 0 0.0855 0 0.0262"/>
              <body name="forearm" pos="0.0855 0 0.0262">
                <joint name="forearm_rotation" axis="0 0 1" range="-4.71 4.71" class="arm_drive_small"/>
                <!-- 1.237 kg; estimate: rod of 0.4207 m, r 0.03 -->
                <inertial pos="0 0.015 0.2" mass="1.237" diaginertia="0.0185 0.0185 0.00056"/>
                <geom name="forearm" class="collision_arm" type="capsule" size="0.035" fromto="0 0 0.06 0 0.0295 0.38"/>
                <body name="wrist" pos="0 0.0295 0.4207">
                  <joint name="wrist_flexion" axis="0 1 0" range="-1.82 1.82" class="arm_drive_small"/>
                  <!-- 1.150 kg; estimate -->
                  <inertial pos="0 -0.015 0.06" mass="1.150" diaginertia="0.002 0.002 0.001"/>
                  <geom name="wrist" class="collision_arm" type="capsule" size="0.035" fromto="0 0 0 0 -0.0295 0.09"/>
                  <body name="flange" pos="0 -0.0295 0.117">
                    <joint name="wrist_rotation" axis="0 0 1" range="-1.57 4.71" class="arm_drive_small"/>
                    <!-- 0.048 kg; estimate: disc r 0.04, h 0.009 -->
                    <inertial pos="0 0 0.0045" mass="0.048" diaginertia="0.00002 0.00002 0.00004"/>
                    <geom class="visual" type="cylinder" size="0.04 0.0045" pos="0 0 0.0045" rgba="0.9 0.2 0.2 1"/>
                    <site name="ee" pos="0 0 0.009" size="0.01"/>
                    <!-- EE payload for mass randomization: 0 kg nominal, a point mass at the flange -->
                    <body name="ee_payload" pos="0 0 0.009">
                      <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- ========================= legs: sx = +1 front / -1 hind, sy = +1 left / -1 right ========================= -->
      <!-- LF: sx +1, sy +1 -->
      <body name="LF_HIP" pos="0.304 0.109 0">
        <joint name="LF_HAA" axis="1 0 0" range="-0.785 0.611" class="leg_drive"/>
        <inertial pos="0.0345 0.003 0" mass="0.366" diaginertia="0.00046 0.00038 0.00038"/>
        <geom class="visual" type="cylinder" size="0.05 0.035" pos="0.0345 0.003 0" zaxis="1 0 0"/>
        <body name="LF_THIGH" pos="0.069 0.006 0">
          <joint name="LF_HFE" axis="0 1 0" range="-9.42 9.42" class="leg_drive"/>
          <inertial pos="0 0.09 -0.1425" mass="5.132" diaginertia="0.08 0.08 0.01"/>
          <geom name="LF_THIGH" class="collision_body" type="capsule" size="0.04" fromto="0 0.09 -0.02 0 0.1805 -0.265"/>
          <geom class="visual" type="cylinder" size="0.06 0.045" pos="0 0.045 0" zaxis="0 1 0"/>
          <body name="LF_SHANK" pos="0 0.1805 -0.285">
            <joint name="LF_KFE" axis="0 1 0" range="-9.42 9.42" class="leg_drive"/>
            <inertial pos="0.04 0.006 -0.145" mass="0.796" diaginertia="0.009 0.009 0.0004"/>
            <geom name="LF_SHANK" class="collision_body" type="capsule" size="0.03" fromto="0 0 0 0.07 0.00987 -0.25347"/>
            <geom name="LF_FOOT" class="collision_foot" pos="0.1 0.0141 -0.3621"/>
            <site name="LF_FOOT" pos="0.1 0.02225 -0.39246" size="0.01"/>
          </body>
        </body>
      </body>
      <!-- LH: sx -1, sy +1 -->
      <body name="LH_HIP" pos="-0.304 0.109 0">
        <joint name="LH_HAA" axis="1 0 0" range="-0.785 0.611" class="leg_drive"/>
        <inertial pos="-0.0345 0.003 0" mass="0.366" diaginertia="0.00046 0.00038 0.00038"/>
        <geom class="visual" type="cylinder" size="0.05 0.035" pos="-0.0345 0.003 0" zaxis="1 0 0"/>
        <body name="LH_THIGH" pos="-0.069 0.006 0">
          <joint name="LH_HFE" axis="0 1 0" range="-9.42 9.42" class="leg_drive"/>
          <inertial pos="0 0.09 -0.1425" mass="5.132" diaginertia="0.08 0.08 0.01"/>
          <geom name="LH_THIGH" class="collision_body" type="capsule" size="0.04" fromto="0 0.09 -0.02 0 0.1805 -0.265"/>
          <geom class="visual" type="cylinder" size="0.06 0.045" pos="0 0.045 0" zaxis="0 1 0"/>
          <body name="LH_SHANK" pos="0 0.1805 -0.285">
            <joint name="LH_KFE" axis="0 1 0" range="-9.42 9.42" class="leg_drive"/>
            <inertial pos="-0.04 0.006 -0.145" mass="0.796" diaginertia="0.009 0.009 0.0004"/>
            <geom name="LH_SHANK" class="collision_body" type="capsule" size="0.03" fromto="0 0 0 -0.07 0.00987 -0.25347"/>
            <geom name="LH_FOOT" class="collision_foot" pos="-0.1 0.0141 -0.3621"/>
            <site name="LH_FOOT" pos="-0.1 0.02225 -0.39246" size="0.01"/>
          </body>
        </body>
      </body>
      <!-- RF: sx +1, sy -1 -->
      <body name="RF_HIP" pos="0.304 -0.109 0">
        <joint name="RF_HAA" axis="1 0 0" range="-0.611 0.785" class="leg_drive"/>
        <inertial pos="0.0345 -0.003 0" mass="0.366" diaginertia="0.00046 0.00038 0.00038"/>
        <geom class="visual" type="cylinder" size="0.05 0.035" pos="0.0345 -0.003 0" zaxis="1 0 0"/>
        <body name="RF_THIGH" pos="0.069 -0.006 0">
          <joint name="RF_HFE" axis="0 1 0" range="-9.42 9.42" class="leg_drive"/>
          <inertial pos="0 -0.09 -0.1425" mass="5.132" diaginertia="0.08 0.08 0.01"/>
          <geom name="RF_THIGH" class="collision_body" type="capsule" size="0.04" fromto="0 -0.09 -0.02 0 -0.1805 -0.265"/>
          <geom class="visual" type="cylinder" size="0.06 0.045" pos="0 -0.045 0" zaxis="0 1 0"/>
          <body name="RF_SHANK" pos="0 -0.1805 -0.285">
            <joint name="RF_KFE" axis="0 1 0" range="-9.42 9.42" class="leg_drive"/>
            <inertial pos="0.04 -0.006 -0.145" mass="0.796" diaginertia="0.009 0.009 0.0004"/>
            <geom name="RF_SHANK" class="collision_body" type="capsule" size="0.03" fromto="0 0 0 0.07 -0.00987 -0.25347"/>
            <geom name="RF_FOOT" class="collision_foot" pos="0.1 -0.0141 -0.3621"/>
            <site name="RF_FOOT" pos="0.1 -0.02225 -0.39246" size="0.01"/>
          </body>
        </body>
      </body>
      <!-- RH: sx -1, sy -1 -->
      <body name="RH_HIP" pos="-0.304 -0.109 0">
        <joint name="RH_HAA" axis="1 0 0" range="-0.611 0.785" class="leg_drive"/>
        <inertial pos="-0.0345 -0.003 0" mass="0.366" diaginertia="0.00046 0.00038 0.00038"/>
        <geom class="visual" type="cylinder" size="0.05 0.035" pos="-0.0345 -0.003 0" zaxis="1 0 0"/>
        <body name="RH_THIGH" pos="-0.069 -0.006 0">
          <joint name="RH_HFE" axis="0 1 0" range="-9.42 9.42" class="leg_drive"/>
          <inertial pos="0 -0.09 -0.1425" mass="5.132" diaginertia="0.08 0.08 0.01"/>
          <geom name="RH_THIGH" class="collision_body" type="capsule" size="0.04" fromto="0 -0.09 -0.02 0 -0.1805 -0.265"/>
          <geom class="visual" type="cylinder" size="0.06 0.045" pos="0 -0.045 0" zaxis="0 1 0"/>
          <body name="RH_SHANK" pos="0 -0.1805 -0.285">
            <joint name="RH_KFE" axis="0 1 0" range="-9.42 9.42" class="leg_drive"/>
            <inertial pos="-0.04 -0.006 -0.145" mass="0.796" diaginertia="0.009 0.009 0.0004"/>
            <geom name="RH_SHANK" class="collision_body" type="capsule" size="0.03" fromto="0 0 0 -0.07 -0.00987 -0.25347"/>
            <geom name="RH_FOOT" class="collision_foot" pos="-0.1 -0.0141 -0.3621"/>
            <site name="RH_FOOT" pos="-0.1 -0.02225 -0.39246" size="0.01"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- actuator order = action order: arm (6), then LF, LH, RF, RH x (HAA, HFE, KFE) -->
  <actuator>
    <position name="shoulder_rotation" joint="shoulder_rotation" class="arm_drive_large"/>
    <position name="shoulder_flexion" joint="shoulder_flexion" class="arm_drive_large"/>
    <position name="elbow_flexion" joint="elbow_flexion" class="arm_drive_large"/>
    <position name="forearm_rotation" joint="forearm_rotation" class="arm_drive_small"/>
    <position name="wrist_flexion" joint="wrist_flexion" class="arm_drive_small"/>
    <position name="wrist_rotation" joint="wrist_rotation" class="arm_drive_small"/>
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

  <!-- read-outs the physics backend exposes (order matters: robots.anymal_d_arm.SENSOR_LAYOUT) -->
  <sensor>
    <!-- net contact force on each foot, world frame: found (1) + force (3) -->
    <contact name="LF_FOOT_contact" geom1="LF_FOOT" reduce="netforce" data="found force"/>
    <contact name="LH_FOOT_contact" geom1="LH_FOOT" reduce="netforce" data="found force"/>
    <contact name="RF_FOOT_contact" geom1="RF_FOOT" reduce="netforce" data="found force"/>
    <contact name="RH_FOOT_contact" geom1="RH_FOOT" reduce="netforce" data="found force"/>
    <!-- undesired contacts: torso, thighs, shanks with the ground (robot); arm links with anything (arm) -->
    <contact name="base_contact" body1="base" body2="world" reduce="netforce" data="found force"/>
    <contact name="LF_THIGH_contact" body1="LF_THIGH" body2="world" reduce="netforce" data="found force"/>
    <contact name="LH_THIGH_contact" body1="LH_THIGH" body2="world" reduce="netforce" data="found force"/>
    <contact name="RF_THIGH_contact" body1="RF_THIGH" body2="world" reduce="netforce" data="found force"/>
    <contact name="RH_THIGH_contact" body1="RH_THIGH" body2="world" reduce="netforce" data="found force"/>
    <contact name="LF_SHANK_contact" geom1="LF_SHANK" body2="world" reduce="netforce" data="found force"/>
    <contact name="LH_SHANK_contact" geom1="LH_SHANK" body2="world" reduce="netforce" data="found force"/>
    <contact name="RF_SHANK_contact" geom1="RF_SHANK" body2="world" reduce="netforce" data="found force"/>
    <contact name="RH_SHANK_contact" geom1="RH_SHANK" body2="world" reduce="netforce" data="found force"/>
    <contact name="upper_arm_contact" body1="upper_arm" reduce="netforce" data="found force"/>
    <contact name="elbow_contact" body1="elbow" reduce="netforce" data="found force"/>
    <contact name="forearm_contact" body1="forearm" reduce="netforce" data="found force"/>
    <contact name="wrist_contact" body1="wrist" reduce="netforce" data="found force"/>
    <!-- velocities, world frame -->
    <framelinvel name="LF_FOOT_linvel" objtype="site" objname="LF_FOOT"/>
    <framelinvel name="LH_FOOT_linvel" objtype="site" objname="LH_FOOT"/>
    <framelinvel name="RF_FOOT_linvel" objtype="site" objname="RF_FOOT"/>
    <framelinvel name="RH_FOOT_linvel" objtype="site" objname="RH_FOOT"/>
    <framelinvel name="ee_linvel" objtype="site" objname="ee"/>
    <frameangvel name="ee_angvel" objtype="site" objname="ee"/>
  </sensor>
</mujoco>
