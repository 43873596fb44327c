<!--
  The stock AgileX Hunter SE: 42 kg, 820 x 640 x 310 mm, wheelbase 0.55 m, track 0.46 m,
  wheel radius 0.135 m, rear drive (two 350 W motors), front Ackermann steering with an
  inner-wheel limit of 22 degrees. Provenance of every number: README.md beside this file.

  Frames and conventions as models/hunter_se_paper/hunter_se_paper.xml: body frame ISO 8855,
  origin at mid-wheelbase on the centre line at wheel-centre height; suspension slide joints
  along chassis z (q > 0: bump). Wheels carry no MuJoCo contact (agro_mj.contact does).
-->
<mujoco model="hunter_se">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="hunter">
      <default class="part">
        <geom type="box" contype="0" conaffinity="0" group="2" rgba="0.22 0.24 0.26 1"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" density="0" contype="1" conaffinity="1" friction="0.6" rgba="1 0 0 0.2"/>
      </default>
      <default class="suspension">
        <joint type="slide" axis="0 0 1" range="-0.04 0.04" stiffness="3000" damping="100" armature="0"/>
      </default>
      <default class="kingpin">
        <joint type="hinge" axis="0 0 1" range="-0.384 0.384" damping="0.2" armature="0.002"/>
      </default>
      <default class="wheel_spin">
        <joint type="hinge" axis="0 1 0" damping="0.01" armature="0"/>
      </default>
      <default class="wheel">
        <geom type="cylinder" size="0.135 0.05" zaxis="0 1 0" contype="0" conaffinity="0" group="1" rgba="0.08 0.08 0.08 1"/>
      </default>
      <default class="hub">
        <geom type="cylinder" size="0.07 0.052" zaxis="0 1 0" contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.62 1"/>
      </default>
      <default class="upright">
        <geom type="box" size="0.03 0.02 0.05" contype="0" conaffinity="0" group="2" rgba="0.5 0.5 0.5 1"/>
      </default>
      <default class="steer_servo">
        <position kp="8000" kv="17" ctrlrange="-0.384 0.384" forcerange="-30 30"/>
      </default>
      <default class="drive_motor">
        <motor ctrlrange="-25 25"/>
      </default>
      <default class="brake">
        <motor ctrlrange="-20 20"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="chassis" pos="0 0 0.133" childclass="hunter">
      <freejoint name="root"/>
      <!-- The seven parts of the paper's Fig. 4 (Eqs. 26-28); masses are estimates (README). -->
      <geom name="part_frame" class="part" size="0.36 0.22 0.025" pos="0 0 0.02" mass="10"/>
      <geom name="part_battery" class="part" size="0.12 0.10 0.05" pos="0.0 0 0.09" mass="6" rgba="0.1 0.3 0.6 1"/>
      <geom name="part_computer" class="part" size="0.08 0.07 0.02" pos="-0.12 0 0.16" mass="2" rgba="0.2 0.5 0.2 1"/>
      <geom name="part_front_assembly" class="part" size="0.06 0.20 0.04" pos="0.28 0 0.05" mass="4"/>
      <geom name="part_rear_assembly" class="part" size="0.07 0.20 0.045" pos="-0.28 0 0.05" mass="7"/>
      <geom name="part_shell" class="part" size="0.41 0.32 0.008" pos="0 0 0.167" mass="3" rgba="0.85 0.85 0.85 1"/>
      <geom name="part_payload" class="part" size="0.08 0.08 0.05" pos="0.1 0 0.231" mass="2" rgba="0.8 0.5 0.1 1"/>
      <geom name="chassis_collision" class="collision" size="0.41 0.32 0.0925" pos="0 0 0.0775"/>
      <site name="imu" pos="-0.02588235 0 0.07567647" size="0.01"/>
      <camera name="chase" mode="trackcom" pos="-2.6 0 1.1" xyaxes="0 -1 0 0.4 0 1"/>
      <camera name="side" mode="trackcom" pos="0 -3.5 0.6" xyaxes="1 0 0 0 0.15 1"/>
      <camera name="top" mode="trackcom" pos="0 0 6" xyaxes="1 0 0 0 1 0"/>
      <camera name="wheel_fl" mode="track" pos="0.9 0.9 0.1" xyaxes="-0.7071 0.7071 0 0 0 1"/>

      <body name="susp_fl" pos="0.275 0.23 0">
        <joint name="susp_fl" class="suspension" springref="-0.02518"/>
        <geom class="upright" mass="0.35"/>
        <body name="steer_fl">
          <joint name="steer_fl" class="kingpin"/>
          <geom class="upright" size="0.02 0.02 0.02" mass="0.15"/>
          <site name="wheel_fl" size="0.01"/>
          <body name="wheel_fl">
            <joint name="wheel_fl" class="wheel_spin"/>
            <geom name="wheel_fl" class="wheel" mass="1.1"/>
            <geom class="hub" mass="0.4"/>
          </body>
        </body>
      </body>
      <body name="susp_fr" pos="0.275 -0.23 0">
        <joint name="susp_fr" class="suspension" springref="-0.02518"/>
        <geom class="upright" mass="0.35"/>
        <body name="steer_fr">
          <joint name="steer_fr" class="kingpin"/>
          <geom class="upright" size="0.02 0.02 0.02" mass="0.15"/>
          <site name="wheel_fr" size="0.01"/>
          <body name="wheel_fr">
            <joint name="wheel_fr" class="wheel_spin"/>
            <geom name="wheel_fr" class="wheel" mass="1.1"/>
            <geom class="hub" mass="0.4"/>
          </body>
        </body>
      </body>
      <body name="susp_rl" pos="-0.275 0.23 0">
        <joint name="susp_rl" class="suspension" springref="-0.03041"/>
        <geom class="upright" mass="0.5"/>
        <site name="wheel_rl" size="0.01"/>
        <body name="wheel_rl">
          <joint name="wheel_rl" class="wheel_spin"/>
          <geom name="wheel_rl" class="wheel" mass="1.1"/>
          <geom class="hub" mass="0.4"/>
        </body>
      </body>
      <body name="susp_rr" pos="-0.275 -0.23 0">
        <joint name="susp_rr" class="suspension" springref="-0.03041"/>
        <geom class="upright" mass="0.5"/>
        <site name="wheel_rr" size="0.01"/>
        <body name="wheel_rr">
          <joint name="wheel_rr" class="wheel_spin"/>
          <geom name="wheel_rr" class="wheel" mass="1.1"/>
          <geom class="hub" mass="0.4"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="steer_fl" class="steer_servo" joint="steer_fl"/>
    <position name="steer_fr" class="steer_servo" joint="steer_fr"/>
    <motor name="drive_rl" class="drive_motor" joint="wheel_rl"/>
    <motor name="drive_rr" class="drive_motor" joint="wheel_rr"/>
    <motor name="brake_fl" class="brake" joint="wheel_fl"/>
    <motor name="brake_fr" class="brake" joint="wheel_fr"/>
    <motor name="brake_rl" class="brake" joint="wheel_rl"/>
    <motor name="brake_rr" class="brake" joint="wheel_rr"/>
  </actuator>

  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accel" site="imu"/>
    <velocimeter name="imu_vel" site="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
  </sensor>
</mujoco>
