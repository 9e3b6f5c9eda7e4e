<mujoco model="35">
  <compiler angle="radian"/>

  <option timestep="0.008" gravity="0 0 -9.80665" density="1000" jacobian="dense">
    <flag contact="disable" autoreset="disable"/>
  </option>

  <worldbody>
    <geom name="mount" size="0.06 0.03 0.01" pos="0 0 1.012" type="box" contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
    <camera name="side" quat="0.707107 0.707107 0 0" pos="0 -0.828 0.88"/>
    <light name="key" pos="0.6 -0.8 1.8" dir="-0.425628 0.59588 -0.681005"/>
    <body name="s0_p0" pos="0 0 1" quat="0 1 0 0" gravcomp="0.681973">
      <inertial pos="0 0 0.00337244" mass="0.0108766" diaginertia="3.70999e-07 2.54908e-06 2.25131e-06"/>
      <joint name="base" type="free" stiffness="15625000" armature="1000" damping="250000"/>
      <geom size="0.0235 0.006 0.0015" type="box" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
      <geom size="0.0045 0.012" pos="0.0175 0 0.012" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
      <geom size="0.0045 0.012" pos="-0.0175 0 0.012" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
      <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
      <site name="s0_p0" size="0.003" rgba="1 1 1 1"/>
      <site name="s0_p0_a0" size="0.002" pos="0.0175 0 0" rgba="0.85 0.25 0.2 1"/>
      <site name="s0_p0_a1" size="0.002" pos="-0.0175 0 0" rgba="0.2 0.4 0.85 1"/>
      <body name="s0_p0_drag0" pos="0 0 0.00980088">
        <inertial pos="0 0 0" mass="1e-06" diaginertia="6.99632e-11 9.37338e-11 1.16423e-10"/>
      </body>
      <body name="s0_p1" pos="0 0 0.024" gravcomp="1.11504">
        <inertial pos="0 0 0.024" mass="0.0121294" diaginertia="8.99408e-07 2.52601e-06 1.73414e-06"/>
        <joint name="s0_j1_axial" type="slide" stiffness="591.667" damping="59.1667"/>
        <joint name="s0_j1_bend" stiffness="0.181198" damping="0.0181198" axis="0 1 0"/>
        <geom size="0.0235 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
        <geom size="0.0045 0.024" pos="0.0175 0 0.024" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
        <geom size="0.0045 0.024" pos="-0.0175 0 0.024" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
        <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
        <site name="s0_p1" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
        <site name="s0_p1_a0" size="0.002" pos="0.0175 0 0.024" rgba="0.85 0.25 0.2 1"/>
        <site name="s0_p1_a1" size="0.002" pos="-0.0175 0 0.024" rgba="0.2 0.4 0.85 1"/>
        <body name="s0_p1_drag0" pos="0 0 0.024">
          <inertial pos="0 0 0" mass="1e-06" diaginertia="1.29154e-10 1.42289e-10 1.16017e-10"/>
        </body>
        <body name="s0_p2" pos="0 0 0.048" gravcomp="1.11504">
          <inertial pos="0 0 0.024" mass="0.0121294" diaginertia="8.99408e-07 2.52601e-06 1.73414e-06"/>
          <joint name="s0_j2_axial" type="slide" stiffness="591.667" damping="59.1667"/>
          <joint name="s0_j2_bend" stiffness="0.181198" damping="0.0181198" axis="0 1 0"/>
          <geom size="0.0235 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
          <geom size="0.0045 0.024" pos="0.0175 0 0.024" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
          <geom size="0.0045 0.024" pos="-0.0175 0 0.024" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
          <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
          <site name="s0_p2" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
          <site name="s0_p2_a0" size="0.002" pos="0.0175 0 0.024" rgba="0.85 0.25 0.2 1"/>
          <site name="s0_p2_a1" size="0.002" pos="-0.0175 0 0.024" rgba="0.2 0.4 0.85 1"/>
          <body name="s0_p2_drag0" pos="0 0 0.024">
            <inertial pos="0 0 0" mass="1e-06" diaginertia="1.29154e-10 1.42289e-10 1.16017e-10"/>
          </body>
          <body name="s0_p3" pos="0 0 0.048" gravcomp="1.11504">
            <inertial pos="0 0 0.024" mass="0.0121294" diaginertia="8.99408e-07 2.52601e-06 1.73414e-06"/>
            <joint name="s0_j3_axial" type="slide" stiffness="591.667" damping="59.1667"/>
            <joint name="s0_j3_bend" stiffness="0.181198" damping="0.0181198" axis="0 1 0"/>
            <geom size="0.0235 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
            <geom size="0.0045 0.024" pos="0.0175 0 0.024" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
            <geom size="0.0045 0.024" pos="-0.0175 0 0.024" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
            <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
            <site name="s0_p3" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
            <site name="s0_p3_a0" size="0.002" pos="0.0175 0 0.024" rgba="0.85 0.25 0.2 1"/>
            <site name="s0_p3_a1" size="0.002" pos="-0.0175 0 0.024" rgba="0.2 0.4 0.85 1"/>
            <body name="s0_p3_drag0" pos="0 0 0.024">
              <inertial pos="0 0 0" mass="1e-06" diaginertia="1.29154e-10 1.42289e-10 1.16017e-10"/>
            </body>
            <body name="s0_p4" pos="0 0 0.048" gravcomp="1.11504">
              <inertial pos="0 0 0.024" mass="0.0121294" diaginertia="8.99408e-07 2.52601e-06 1.73414e-06"/>
              <joint name="s0_j4_axial" type="slide" stiffness="591.667" damping="59.1667"/>
              <joint name="s0_j4_bend" stiffness="0.181198" damping="0.0181198" axis="0 1 0"/>
              <geom size="0.0235 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
              <geom size="0.0045 0.024" pos="0.0175 0 0.024" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
              <geom size="0.0045 0.024" pos="-0.0175 0 0.024" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
              <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
              <site name="s0_p4" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
              <site name="s0_p4_a0" size="0.002" pos="0.0175 0 0.024" rgba="0.85 0.25 0.2 1"/>
              <site name="s0_p4_a1" size="0.002" pos="-0.0175 0 0.024" rgba="0.2 0.4 0.85 1"/>
              <body name="s0_p4_drag0" pos="0 0 0.024">
                <inertial pos="0 0 0" mass="1e-06" diaginertia="1.29154e-10 1.42289e-10 1.16017e-10"/>
              </body>
              <body name="s0_p5" pos="0 0 0.048" gravcomp="0.681973">
                <inertial pos="0 0 0.0206276" mass="0.0108766" diaginertia="3.70999e-07 2.54908e-06 2.25131e-06"/>
                <joint name="s0_j5_axial" type="slide" stiffness="591.667" damping="59.1667"/>
                <joint name="s0_j5_bend" stiffness="0.181198" damping="0.0181198" axis="0 1 0"/>
                <geom size="0.0235 0.006 0.0015" pos="0 0 0.024" type="box" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                <geom size="0.0045 0.012" pos="0.0175 0 0.012" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
                <geom size="0.0045 0.012" pos="-0.0175 0 0.012" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
                <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
                <site name="s0_p5" size="0.003" pos="0 0 0.024" rgba="1 1 1 1"/>
                <site name="s0_p5_a0" size="0.002" pos="0.0175 0 0.024" rgba="0.85 0.25 0.2 1"/>
                <site name="s0_p5_a1" size="0.002" pos="-0.0175 0 0.024" rgba="0.2 0.4 0.85 1"/>
                <site name="tip" size="0.004" pos="0 0 0.024" rgba="1 0.8 0 1"/>
                <body name="s0_p5_drag0" pos="0 0 0.0141991">
                  <inertial pos="0 0 0" mass="1e-06" diaginertia="6.99632e-11 9.37338e-11 1.16423e-10"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="s0_a0" springlength="0">
      <joint joint="s0_j1_axial" coef="1"/>
      <joint joint="s0_j1_bend" coef="-0.0175"/>
      <joint joint="s0_j2_axial" coef="1"/>
      <joint joint="s0_j2_bend" coef="-0.0175"/>
      <joint joint="s0_j3_axial" coef="1"/>
      <joint joint="s0_j3_bend" coef="-0.0175"/>
      <joint joint="s0_j4_axial" coef="1"/>
      <joint joint="s0_j4_bend" coef="-0.0175"/>
      <joint joint="s0_j5_axial" coef="1"/>
      <joint joint="s0_j5_bend" coef="-0.0175"/>
    </fixed>
    <fixed name="s0_a1" springlength="0">
      <joint joint="s0_j1_axial" coef="1"/>
      <joint joint="s0_j1_bend" coef="0.0175"/>
      <joint joint="s0_j2_axial" coef="1"/>
      <joint joint="s0_j2_bend" coef="0.0175"/>
      <joint joint="s0_j3_axial" coef="1"/>
      <joint joint="s0_j3_bend" coef="0.0175"/>
      <joint joint="s0_j4_axial" coef="1"/>
      <joint joint="s0_j4_bend" coef="0.0175"/>
      <joint joint="s0_j5_axial" coef="1"/>
      <joint joint="s0_j5_bend" coef="0.0175"/>
    </fixed>
  </tendon>

  <actuator>
    <general name="s0_a0" tendon="s0_a0" ctrlrange="0 82737.1" ctrllimited="true" dyntype="filterexact" dynprm="0.15" gaintype="affine" gainprm="-0.0001 -0.00138889"/>
    <general name="s0_a1" tendon="s0_a1" ctrlrange="0 82737.1" ctrllimited="true" dyntype="filterexact" dynprm="0.15" gaintype="affine" gainprm="-0.0001 -0.00138889"/>
  </actuator>
</mujoco>
