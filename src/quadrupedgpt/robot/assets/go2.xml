<!-- QuadrupedGPT's own Unitree Go2 model.
     Written from the published Go2 facts (link offsets, masses, inertias, joint ranges, torque limits,
     foot spheres); primitive collision geometry and simple visuals, no meshes.
     Joint and actuator order: FL, FR, RL, RR x (hip, thigh, calf). Actuators are torque motors.
     The IMU's gyro and accelerometer at the site "imu" are added in code (robot/sensors.py
     add_imu_sensors), for this model and the official one alike.
     Contact and solver as the official model (mujoco_menagerie unitree_go2): elliptic cones,
     impratio 100, Euler integration, foot spheres condim 6 with priority 1 and friction 0.8 0.02 0.01.
     Deviations, each measured (docs/locomotion.md, "The model against the official one"):
     joint damping 0.1 N m s/rad instead of 2, MuJoCo's default foot solimp instead of 0.015 1 0.031,
     timestep 2.5 ms instead of MuJoCo's default 2 ms (two physics steps per 5 ms control step). -->
<mujoco model="quadrupedgpt_go2">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0025" cone="elliptic" impratio="100"/>
  <default>
    <default class="go2">
      <geom friction="0.6" margin="0.001" condim="1"/>
      <joint axis="0 1 0" damping="0.1" armature="0.01" frictionloss="0.2"/>
      <motor ctrlrange="-23.7 23.7"/>
      <default class="abduction">
        <joint axis="1 0 0" range="-1.0472 1.0472"/>
      </default>
      <default class="front_thigh">
        <joint range="-1.5708 3.4907"/>
      </default>
      <default class="rear_thigh">
        <joint range="-0.5236 4.5379"/>
      </default>
      <default class="thigh_motor"/>
      <default class="knee">
        <joint range="-2.7227 -0.83776"/>
        <motor ctrlrange="-45.43 45.43"/>
      </default>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" rgba="0.5 0.5 0.5 0"/>
        <default class="foot">
          <geom type="sphere" size="0.022" pos="-0.002 0 -0.213" priority="1"
                condim="6" friction="0.8 0.02 0.01" rgba="0.1 0.1 0.1 1" group="2"/>
        </default>
      </default>
    </default>
  </default>
  <asset>
    <material name="body" rgba="0.82 0.84 0.88 1"/>
    <material name="dark" rgba="0.12 0.12 0.14 1"/>
    <material name="silver" rgba="0.67 0.69 0.77 1"/>
    <material name="lens" rgba="0.05 0.05 0.3 1"/>
  </asset>
  <worldbody>
    <body name="base" pos="0 0 0.445" childclass="go2">
      <inertial pos="0.021112 0 -0.005366" quat="-0.000543471 0.713435 -0.00173769 0.700719" mass="6.921"
                diaginertia="0.107027 0.0980771 0.0244531"/>
      <freejoint name="root"/>
      <geom class="visual" type="box" size="0.19 0.05 0.058" material="body"/>
      <geom class="visual" type="box" size="0.03 0.045 0.045" pos="0.27 0 0.01" material="dark"/>
      <geom class="visual" type="box" size="0.005 0.02 0.012" pos="0.302 0 0.02" material="lens"/>
      <geom class="collision" type="box" size="0.1881 0.04675 0.057"/>
      <geom class="collision" type="cylinder" size="0.05 0.045" pos="0.285 0 0.01"/>
      <geom class="collision" type="sphere" size="0.047" pos="0.293 0 -0.06"/>
      <site name="imu" pos="-0.02557 0 0.04232"/>
      <!-- front RGB-D camera (D435i-like: 87 x 58 deg), looking forward and 15 deg down -->
      <camera name="head_rgbd" pos="0.305 0 0.02" xyaxes="0 -1 0 0.258819 0 0.965926" fovy="58"/>
      <body name="FL_hip" pos="0.1934 0.0465 0">
        <inertial pos="-0.0054 0.00194 -0.000105" quat="0.497014 0.499245 0.505462 0.498237" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FL_hip_joint" class="abduction"/>
        <geom class="visual" type="cylinder" size="0.046 0.025" pos="0 0.070 0" quat="1 1 0 0" material="dark"/>
        <geom class="collision" type="cylinder" size="0.046 0.02" pos="0 0.080 0" quat="1 1 0 0"/>
        <body name="FL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FL_thigh_joint" class="front_thigh"/>
          <geom class="visual" type="box" size="0.11 0.014 0.02" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" material="silver"/>
          <geom class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622 -0.141417" quat="0.710672 0.00154099 -0.00450087 0.703508" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="FL_calf_joint" class="knee"/>
            <geom class="visual" type="capsule" size="0.013" fromto="0.005 0 0 0 0 -0.2" material="dark"/>
            <geom class="collision" type="cylinder" size="0.012 0.06" pos="0.008 0 -0.06" quat="0.994493 0 -0.104807 0"/>
            <geom class="collision" type="cylinder" size="0.011 0.0325" pos="0.02 0 -0.148" quat="0.999688 0 0.0249974 0"/>
            <geom name="FL" class="foot"/>
            <site name="FL_foot" pos="-0.002 0 -0.213" size="0.005"/>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.1934 -0.0465 0">
        <inertial pos="-0.0054 -0.00194 -0.000105" quat="0.498237 0.505462 0.499245 0.497014" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FR_hip_joint" class="abduction"/>
        <geom class="visual" type="cylinder" size="0.046 0.025" pos="0 -0.070 0" quat="1 1 0 0" material="dark"/>
        <geom class="collision" type="cylinder" size="0.046 0.02" pos="0 -0.080 0" quat="1 1 0 0"/>
        <body name="FR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FR_thigh_joint" class="front_thigh"/>
          <geom class="visual" type="box" size="0.11 0.014 0.02" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" material="silver"/>
          <geom class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622 -0.141417" quat="0.703508 -0.00450087 0.00154099 0.710672" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="FR_calf_joint" class="knee"/>
            <geom class="visual" type="capsule" size="0.013" fromto="0.005 0 0 0 0 -0.2" material="dark"/>
            <geom class="collision" type="cylinder" size="0.012 0.06" pos="0.008 0 -0.06" quat="0.994493 0 -0.104807 0"/>
            <geom class="collision" type="cylinder" size="0.011 0.0325" pos="0.02 0 -0.148" quat="0.999688 0 0.0249974 0"/>
            <geom name="FR" class="foot"/>
            <site name="FR_foot" pos="-0.002 0 -0.213" size="0.005"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1934 0.0465 0">
        <inertial pos="0.0054 0.00194 -0.000105" quat="0.505462 0.498237 0.497014 0.499245" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RL_hip_joint" class="abduction"/>
        <geom class="visual" type="cylinder" size="0.046 0.025" pos="0 0.070 0" quat="1 1 0 0" material="dark"/>
        <geom class="collision" type="cylinder" size="0.046 0.02" pos="0 0.080 0" quat="1 1 0 0"/>
        <body name="RL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RL_thigh_joint" class="rear_thigh"/>
          <geom class="visual" type="box" size="0.11 0.014 0.02" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" material="silver"/>
          <geom class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622 -0.141417" quat="0.710672 0.00154099 -0.00450087 0.703508" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="RL_calf_joint" class="knee"/>
            <geom class="visual" type="capsule" size="0.013" fromto="0.005 0 0 0 0 -0.2" material="dark"/>
            <geom class="collision" type="cylinder" size="0.012 0.06" pos="0.008 0 -0.06" quat="0.994493 0 -0.104807 0"/>
            <geom class="collision" type="cylinder" size="0.011 0.0325" pos="0.02 0 -0.148" quat="0.999688 0 0.0249974 0"/>
            <geom name="RL" class="foot"/>
            <site name="RL_foot" pos="-0.002 0 -0.213" size="0.005"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1934 -0.0465 0">
        <inertial pos="0.0054 -0.00194 -0.000105" quat="0.499245 0.497014 0.498237 0.505462" mass="0.678" diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RR_hip_joint" class="abduction"/>
        <geom class="visual" type="cylinder" size="0.046 0.025" pos="0 -0.070 0" quat="1 1 0 0" material="dark"/>
        <geom class="collision" type="cylinder" size="0.046 0.02" pos="0 -0.080 0" quat="1 1 0 0"/>
        <body name="RR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152" diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RR_thigh_joint" class="rear_thigh"/>
          <geom class="visual" type="box" size="0.11 0.014 0.02" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0" material="silver"/>
          <geom class="collision" type="box" size="0.1065 0.01225 0.017" pos="0 0 -0.1065" quat="0.707107 0 0.707107 0"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622 -0.141417" quat="0.703508 -0.00450087 0.00154099 0.710672" mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="RR_calf_joint" class="knee"/>
            <geom class="visual" type="capsule" size="0.013" fromto="0.005 0 0 0 0 -0.2" material="dark"/>
            <geom class="collision" type="cylinder" size="0.012 0.06" pos="0.008 0 -0.06" quat="0.994493 0 -0.104807 0"/>
            <geom class="collision" type="cylinder" size="0.011 0.0325" pos="0.02 0 -0.148" quat="0.999688 0 0.0249974 0"/>
            <geom name="RR" class="foot"/>
            <site name="RR_foot" pos="-0.002 0 -0.213" size="0.005"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="FL_hip" joint="FL_hip_joint" class="abduction"/>
    <motor name="FL_thigh" joint="FL_thigh_joint" class="thigh_motor"/>
    <motor name="FL_calf" joint="FL_calf_joint" class="knee"/>
    <motor name="FR_hip" joint="FR_hip_joint" class="abduction"/>
    <motor name="FR_thigh" joint="FR_thigh_joint" class="thigh_motor"/>
    <motor name="FR_calf" joint="FR_calf_joint" class="knee"/>
    <motor name="RL_hip" joint="RL_hip_joint" class="abduction"/>
    <motor name="RL_thigh" joint="RL_thigh_joint" class="thigh_motor"/>
    <motor name="RL_calf" joint="RL_calf_joint" class="knee"/>
    <motor name="RR_hip" joint="RR_hip_joint" class="abduction"/>
    <motor name="RR_thigh" joint="RR_thigh_joint" class="thigh_motor"/>
    <motor name="RR_calf" joint="RR_calf_joint" class="knee"/>
  </actuator>
  <keyframe>
    <key name="home" qpos="0 0 0.27 1 0 0 0 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8"/>
  </keyframe>
</mujoco>
