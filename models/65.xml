<mujoco model="65">
  <compiler angle="radian"/>

  <option timestep="0.008" gravity="0 0 -9.80665" density="1000" viscosity="0.0009" jacobian="dense">
    <flag contact="disable" autoreset="disable"/>
  </option>

  <worldbody>
    <geom name="mount" size="0.06 0.03 0.01" pos="0 0 1.012" type="box" contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
    <camera name="side" quat="0.707107 0.707107 0 0" pos="0 -0.828 0.88"/>
    <light name="key" pos="0.6 -0.8 1.8" dir="-0.425628 0.59588 -0.681005"/>
    <body name="s0_p0" pos="0 0 1" quat="0 1 0 0" gravcomp="0.695562">
      <inertial pos="0 0 0.00288006" quat="0.5 0.5 0.5 0.5" mass="0.0122168" diaginertia="8.37799e-06 8.08226e-06 4.01195e-07"/>
      <joint name="base" type="free" armature="1000"/>
      <geom size="0.0385 0.006 0.0015" type="box" contype="2" rgba="0.75 0.75 0.72 1" fluidshape="ellipsoid" mass="0"/>
      <geom size="0.0045 0.012" pos="0.0325 0 0.012" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" fluidshape="ellipsoid" mass="0"/>
      <geom size="0.0045 0.012" pos="-0.0325 0 0.012" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" fluidshape="ellipsoid" mass="0"/>
      <site name="s0_p0" size="0.003" rgba="1 1 1 1"/>
      <site name="s0_p0_a0" size="0.002" pos="0.0325 0 0" rgba="0.85 0.25 0.2 1"/>
      <site name="s0_p0_a1" size="0.002" pos="-0.0325 0 0" rgba="0.2 0.4 0.85 1"/>
      <body name="s0_p1" pos="0 0 0.024" gravcomp="1.08428">
        <inertial pos="0 0 0.024" quat="0.5 0.5 0.5 0.5" mass="0.0134696" diaginertia="6.99133e-06 6.2145e-06 9.16612e-07"/>
        <joint name="s0_j1_axial" type="slide" damping="59.1667"/>
        <joint name="s0_j1_bend" damping="0.0624948" axis="0 1 0"/>
        <geom size="0.0385 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" fluidshape="ellipsoid" mass="0"/>
        <geom size="0.0045 0.024" pos="0.0325 0 0.024" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" fluidshape="ellipsoid" mass="0"/>
        <geom size="0.0045 0.024" pos="-0.0325 0 0.024" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" fluidshape="ellipsoid" mass="0"/>
        <site name="s0_j1_a0" size="0.0015" pos="0.0325 0 0" rgba="0.85 0.25 0.2 1"/>
        <site name="s0_j1_a1" size="0.0015" pos="-0.0325 0 0" rgba="0.2 0.4 0.85 1"/>
        <site name="s0_p1" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
        <site name="s0_p1_a0" size="0.002" pos="0.0325 0 0.024" rgba="0.85 0.25 0.2 1"/>
        <site name="s0_p1_a1" size="0.002" pos="-0.0325 0 0.024" rgba="0.2 0.4 0.85 1"/>
        <body name="s0_p2" pos="0 0 0.048" gravcomp="1.08428">
          <inertial pos="0 0 0.024" quat="0.5 0.5 0.5 0.5" mass="0.0134696" diaginertia="6.99133e-06 6.2145e-06 9.16612e-07"/>
          <joint name="s0_j2_axial" type="slide" damping="59.1667"/>
          <joint name="s0_j2_bend" damping="0.0624948" axis="0 1 0"/>
          <geom size="0.0385 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" fluidshape="ellipsoid" mass="0"/>
          <geom size="0.0045 0.024" pos="0.0325 0 0.024" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" fluidshape="ellipsoid" mass="0"/>
          <geom size="0.0045 0.024" pos="-0.0325 0 0.024" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" fluidshape="ellipsoid" mass="0"/>
          <site name="s0_j2_a0" size="0.0015" pos="0.0325 0 0" rgba="0.85 0.25 0.2 1"/>
          <site name="s0_j2_a1" size="0.0015" pos="-0.0325 0 0" rgba="0.2 0.4 0.85 1"/>
          <site name="s0_p2" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
          <site name="s0_p2_a0" size="0.002" pos="0.0325 0 0.024" rgba="0.85 0.25 0.2 1"/>
          <site name="s0_p2_a1" size="0.002" pos="-0.0325 0 0.024" rgba="0.2 0.4 0.85 1"/>
          <body name="s0_p3" pos="0 0 0.048" gravcomp="1.08428">
            <inertial pos="0 0 0.024" quat="0.5 0.5 0.5 0.5" mass="0.0134696" diaginertia="6.99133e-06 6.2145e-06 9.16612e-07"/>
            <joint name="s0_j3_axial" type="slide" damping="59.1667"/>
            <joint name="s0_j3_bend" damping="0.0624948" axis="0 1 0"/>
            <geom size="0.0385 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" fluidshape="ellipsoid" mass="0"/>
            <geom size="0.0045 0.024" pos="0.0325 0 0.024" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" fluidshape="ellipsoid" mass="0"/>
            <geom size="0.0045 0.024" pos="-0.0325 0 0.024" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" fluidshape="ellipsoid" mass="0"/>
            <site name="s0_j3_a0" size="0.0015" pos="0.0325 0 0" rgba="0.85 0.25 0.2 1"/>
            <site name="s0_j3_a1" size="0.0015" pos="-0.0325 0 0" rgba="0.2 0.4 0.85 1"/>
            <site name="s0_p3" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
            <site name="s0_p3_a0" size="0.002" pos="0.0325 0 0.024" rgba="0.85 0.25 0.2 1"/>
            <site name="s0_p3_a1" size="0.002" pos="-0.0325 0 0.024" rgba="0.2 0.4 0.85 1"/>
            <body name="s0_p4" pos="0 0 0.048" gravcomp="1.08428">
              <inertial pos="0 0 0.024" quat="0.5 0.5 0.5 0.5" mass="0.0134696" diaginertia="6.99133e-06 6.2145e-06 9.16612e-07"/>
              <joint name="s0_j4_axial" type="slide" damping="59.1667"/>
              <joint name="s0_j4_bend" damping="0.0624948" axis="0 1 0"/>
              <geom size="0.0385 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" fluidshape="ellipsoid" mass="0"/>
              <geom size="0.0045 0.024" pos="0.0325 0 0.024" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" fluidshape="ellipsoid" mass="0"/>
              <geom size="0.0045 0.024" pos="-0.0325 0 0.024" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" fluidshape="ellipsoid" mass="0"/>
              <site name="s0_j4_a0" size="0.0015" pos="0.0325 0 0" rgba="0.85 0.25 0.2 1"/>
              <site name="s0_j4_a1" size="0.0015" pos="-0.0325 0 0" rgba="0.2 0.4 0.85 1"/>
              <site name="s0_p4" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
              <site name="s0_p4_a0" size="0.002" pos="0.0325 0 0.024" rgba="0.85 0.25 0.2 1"/>
              <site name="s0_p4_a1" size="0.002" pos="-0.0325 0 0.024" rgba="0.2 0.4 0.85 1"/>
              <body name="s0_p5" pos="0 0 0.048" gravcomp="0.695562">
                <inertial pos="0 0 0.0211199" quat="0.5 0.5 0.5 0.5" mass="0.0122168" diaginertia="8.37799e-06 8.08226e-06 4.01195e-07"/>
                <joint name="s0_j5_axial" type="slide" damping="59.1667"/>
                <joint name="s0_j5_bend" damping="0.0624948" axis="0 1 0"/>
                <geom size="0.0385 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" fluidshape="ellipsoid" mass="0"/>
                <geom size="0.0045 0.012" pos="0.0325 0 0.012" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" fluidshape="ellipsoid" mass="0"/>
                <geom size="0.0045 0.012" pos="-0.0325 0 0.012" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" fluidshape="ellipsoid" mass="0"/>
                <site name="s0_j5_a0" size="0.0015" pos="0.0325 0 0" rgba="0.85 0.25 0.2 1"/>
                <site name="s0_j5_a1" size="0.0015" pos="-0.0325 0 0" rgba="0.2 0.4 0.85 1"/>
                <site name="s0_p5" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
                <site name="s0_p5_a0" size="0.002" pos="0.0325 0 0.024" rgba="0.85 0.25 0.2 1"/>
                <site name="s0_p5_a1" size="0.002" pos="-0.0325 0 0.024" rgba="0.2 0.4 0.85 1"/>
                <site name="tip" size="0.004" pos="0 0 0.024" rgba="1 0.8 0 1"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <spatial name="s0_a0" width="0.0015" rgba="0.85 0.25 0.2 1" springlength="0.24">
      <site site="s0_p0_a0"/>
      <site site="s0_j1_a0"/>
      <site site="s0_p1_a0"/>
      <site site="s0_j2_a0"/>
      <site site="s0_p2_a0"/>
      <site site="s0_j3_a0"/>
      <site site="s0_p3_a0"/>
      <site site="s0_j4_a0"/>
      <site site="s0_p4_a0"/>
      <site site="s0_j5_a0"/>
      <site site="s0_p5_a0"/>
    </spatial>
    <spatial name="s0_a0_e0" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p0_a0"/>
      <site site="s0_j1_a0"/>
      <site site="s0_p1_a0"/>
    </spatial>
    <spatial name="s0_a0_e1" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p1_a0"/>
      <site site="s0_j2_a0"/>
      <site site="s0_p2_a0"/>
    </spatial>
    <spatial name="s0_a0_e2" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p2_a0"/>
      <site site="s0_j3_a0"/>
      <site site="s0_p3_a0"/>
    </spatial>
    <spatial name="s0_a0_e3" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p3_a0"/>
      <site site="s0_j4_a0"/>
      <site site="s0_p4_a0"/>
    </spatial>
    <spatial name="s0_a0_e4" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p4_a0"/>
      <site site="s0_j5_a0"/>
      <site site="s0_p5_a0"/>
    </spatial>
    <spatial name="s0_a1" width="0.0015" rgba="0.2 0.4 0.85 1" springlength="0.24">
      <site site="s0_p0_a1"/>
      <site site="s0_j1_a1"/>
      <site site="s0_p1_a1"/>
      <site site="s0_j2_a1"/>
      <site site="s0_p2_a1"/>
      <site site="s0_j3_a1"/>
      <site site="s0_p3_a1"/>
      <site site="s0_j4_a1"/>
      <site site="s0_p4_a1"/>
      <site site="s0_j5_a1"/>
      <site site="s0_p5_a1"/>
    </spatial>
    <spatial name="s0_a1_e0" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p0_a1"/>
      <site site="s0_j1_a1"/>
      <site site="s0_p1_a1"/>
    </spatial>
    <spatial name="s0_a1_e1" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p1_a1"/>
      <site site="s0_j2_a1"/>
      <site site="s0_p2_a1"/>
    </spatial>
    <spatial name="s0_a1_e2" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p2_a1"/>
      <site site="s0_j3_a1"/>
      <site site="s0_p3_a1"/>
    </spatial>
    <spatial name="s0_a1_e3" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p3_a1"/>
      <site site="s0_j4_a1"/>
      <site site="s0_p4_a1"/>
    </spatial>
    <spatial name="s0_a1_e4" width="0.0005" stiffness="295.833" rgba="0 0 0 0" springlength="0.048">
      <site site="s0_p4_a1"/>
      <site site="s0_j5_a1"/>
      <site site="s0_p5_a1"/>
    </spatial>
  </tendon>

  <equality>
    <weld name="base_weld" body1="s0_p0" body2="world" anchor="0 0 1" solref="0.016"/>
  </equality>

  <actuator>
    <general name="s0_a0" tendon="s0_a0" ctrlrange="0 82737.1" ctrllimited="true" dyntype="filterexact" dynprm="0.15" gaintype="affine" gainprm="0.000233333 -0.00138889"/>
    <general name="s0_a1" tendon="s0_a1" ctrlrange="0 82737.1" ctrllimited="true" dyntype="filterexact" dynprm="0.15" gaintype="affine" gainprm="0.000233333 -0.00138889"/>
  </actuator>
</mujoco>
