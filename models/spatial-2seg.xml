<mujoco model="spatial-2seg">
  <compiler angle="radian"/>

  <option gravity="0 0 -9.80665" density="1000" jacobian="dense">
    <flag contact="disable" autoreset="disable"/>
  </option>

  <worldbody>
    <geom name="mount" size="0.06 0.03 0.01" pos="0 0 0.612" type="box" contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
    <camera name="side" quat="0.707107 0.707107 0 0" pos="0 -0.85 0.475"/>
    <light name="key" pos="0.6 -0.8 1.4" dir="-0.425628 0.59588 -0.681005"/>
    <body name="s0_p0" pos="0 0 0.6" quat="0 1 0 0" gravcomp="1.11601">
      <inertial pos="0 0 0.005" mass="0.0162708" diaginertia="6.06086e-07 6.06086e-07 1.09431e-06"/>
      <joint name="base" type="free" stiffness="250000000" armature="1000" damping="1000000"/>
      <geom size="0.017 0.0005" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
      <geom size="0.017 0.005" pos="0 0 0.005" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
      <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
      <site name="s0_p0" size="0.003" rgba="1 1 1 1"/>
      <site name="s0_p0_a0" size="0.002" pos="0 0.0105 0" rgba="0.85 0.25 0.2 1"/>
      <site name="s0_p0_a1" size="0.002" pos="-0.00909327 -0.00525 0" rgba="0.2 0.4 0.85 1"/>
      <site name="s0_p0_a2" size="0.002" pos="0.00909327 -0.00525 0" rgba="0.25 0.7 0.3 1"/>
      <body name="s0_p0_drag0" pos="0 0 0.005">
        <inertial pos="0 0 0" mass="1e-06" diaginertia="5.0855e-10 5.0855e-10 5.01513e-13"/>
      </body>
      <body name="s0_p0_drag1" pos="0 0 0.005">
        <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="5.0855e-10 5.0855e-10 5.01513e-13"/>
      </body>
      <body name="s0_p1" pos="0 0 0.01" gravcomp="1.11594">
        <inertial pos="0 0 0.01" mass="0.0325436" diaginertia="1.57185e-06 1.57185e-06 2.18862e-06"/>
        <joint name="s0_j1_axial" type="slide" stiffness="5000" damping="250"/>
        <joint name="s0_j1_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
        <joint name="s0_j1_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
        <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
        <geom size="0.017 0.01" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
        <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
        <site name="s0_p1" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
        <site name="s0_p1_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
        <site name="s0_p1_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
        <site name="s0_p1_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
        <body name="s0_p1_drag0" pos="0 0 0.01">
          <inertial pos="0 0 0" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
        </body>
        <body name="s0_p1_drag1" pos="0 0 0.01">
          <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
        </body>
        <body name="s0_p2" pos="0 0 0.02" gravcomp="1.11594">
          <inertial pos="0 0 0.01" mass="0.0325436" diaginertia="1.57185e-06 1.57185e-06 2.18862e-06"/>
          <joint name="s0_j2_axial" type="slide" stiffness="5000" damping="250"/>
          <joint name="s0_j2_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
          <joint name="s0_j2_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
          <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
          <geom size="0.017 0.01" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
          <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
          <site name="s0_p2" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
          <site name="s0_p2_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
          <site name="s0_p2_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
          <site name="s0_p2_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
          <body name="s0_p2_drag0" pos="0 0 0.01">
            <inertial pos="0 0 0" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
          </body>
          <body name="s0_p2_drag1" pos="0 0 0.01">
            <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
          </body>
          <body name="s0_p3" pos="0 0 0.02" gravcomp="1.11594">
            <inertial pos="0 0 0.01" mass="0.0325436" diaginertia="1.57185e-06 1.57185e-06 2.18862e-06"/>
            <joint name="s0_j3_axial" type="slide" stiffness="5000" damping="250"/>
            <joint name="s0_j3_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
            <joint name="s0_j3_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
            <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
            <geom size="0.017 0.01" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
            <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
            <site name="s0_p3" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
            <site name="s0_p3_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
            <site name="s0_p3_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
            <site name="s0_p3_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
            <body name="s0_p3_drag0" pos="0 0 0.01">
              <inertial pos="0 0 0" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
            </body>
            <body name="s0_p3_drag1" pos="0 0 0.01">
              <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
            </body>
            <body name="s0_p4" pos="0 0 0.02" gravcomp="1.11594">
              <inertial pos="0 0 0.01" mass="0.0325436" diaginertia="1.57185e-06 1.57185e-06 2.18862e-06"/>
              <joint name="s0_j4_axial" type="slide" stiffness="5000" damping="250"/>
              <joint name="s0_j4_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
              <joint name="s0_j4_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
              <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
              <geom size="0.017 0.01" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
              <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
              <site name="s0_p4" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
              <site name="s0_p4_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
              <site name="s0_p4_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
              <site name="s0_p4_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
              <body name="s0_p4_drag0" pos="0 0 0.01">
                <inertial pos="0 0 0" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
              </body>
              <body name="s0_p4_drag1" pos="0 0 0.01">
                <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
              </body>
              <body name="s0_p5" pos="0 0 0.02" gravcomp="1.02747">
                <inertial pos="0 0 0.0225" mass="0.0795285" diaginertia="8.63539e-06 8.63539e-06 5.69807e-06"/>
                <joint name="s0_j5_axial" type="slide" stiffness="5000" damping="250"/>
                <joint name="s0_j5_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
                <joint name="s0_j5_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
                <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                <geom size="0.017 0.005" pos="0 0 0.005" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
                <geom size="0.017 0.0125" pos="0 0 0.0225" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
                <geom size="0.017 0.0005" pos="0 0 0.035" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                <geom size="0.017 0.005" pos="0 0 0.04" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
                <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
                <site name="s0_p5" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
                <site name="s0_p5_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
                <site name="s0_p5_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
                <site name="s0_p5_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
                <site name="s1_p0" size="0.003" pos="0 0 0.035" rgba="1 1 1 1"/>
                <site name="s1_p0_a0" size="0.002" pos="0 0.0105 0.035" rgba="0.85 0.25 0.2 1"/>
                <site name="s1_p0_a1" size="0.002" pos="-0.00909327 -0.00525 0.035" rgba="0.2 0.4 0.85 1"/>
                <site name="s1_p0_a2" size="0.002" pos="0.00909327 -0.00525 0.035" rgba="0.25 0.7 0.3 1"/>
                <body name="s0_p5_drag0" pos="0 0 0.0225">
                  <inertial pos="0 0 0" mass="1e-06" diaginertia="2.28847e-09 2.28847e-09 2.25681e-12"/>
                </body>
                <body name="s0_p5_drag1" pos="0 0 0.0225">
                  <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="2.28847e-09 2.28847e-09 2.25681e-12"/>
                </body>
                <body name="s1_p1" pos="0 0 0.045" gravcomp="1.11594">
                  <inertial pos="0 0 0.01" mass="0.0325436" diaginertia="1.57185e-06 1.57185e-06 2.18862e-06"/>
                  <joint name="s1_j1_axial" type="slide" stiffness="5000" damping="250"/>
                  <joint name="s1_j1_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
                  <joint name="s1_j1_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
                  <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                  <geom size="0.017 0.01" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
                  <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
                  <site name="s1_p1" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
                  <site name="s1_p1_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
                  <site name="s1_p1_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
                  <site name="s1_p1_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
                  <body name="s1_p1_drag0" pos="0 0 0.01">
                    <inertial pos="0 0 0" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
                  </body>
                  <body name="s1_p1_drag1" pos="0 0 0.01">
                    <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
                  </body>
                  <body name="s1_p2" pos="0 0 0.02" gravcomp="1.11594">
                    <inertial pos="0 0 0.01" mass="0.0325436" diaginertia="1.57185e-06 1.57185e-06 2.18862e-06"/>
                    <joint name="s1_j2_axial" type="slide" stiffness="5000" damping="250"/>
                    <joint name="s1_j2_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
                    <joint name="s1_j2_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
                    <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                    <geom size="0.017 0.01" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
                    <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
                    <site name="s1_p2" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
                    <site name="s1_p2_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
                    <site name="s1_p2_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
                    <site name="s1_p2_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
                    <body name="s1_p2_drag0" pos="0 0 0.01">
                      <inertial pos="0 0 0" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
                    </body>
                    <body name="s1_p2_drag1" pos="0 0 0.01">
                      <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
                    </body>
                    <body name="s1_p3" pos="0 0 0.02" gravcomp="1.11594">
                      <inertial pos="0 0 0.01" mass="0.0325436" diaginertia="1.57185e-06 1.57185e-06 2.18862e-06"/>
                      <joint name="s1_j3_axial" type="slide" stiffness="5000" damping="250"/>
                      <joint name="s1_j3_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
                      <joint name="s1_j3_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
                      <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                      <geom size="0.017 0.01" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
                      <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
                      <site name="s1_p3" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
                      <site name="s1_p3_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
                      <site name="s1_p3_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
                      <site name="s1_p3_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
                      <body name="s1_p3_drag0" pos="0 0 0.01">
                        <inertial pos="0 0 0" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
                      </body>
                      <body name="s1_p3_drag1" pos="0 0 0.01">
                        <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
                      </body>
                      <body name="s1_p4" pos="0 0 0.02" gravcomp="1.11594">
                        <inertial pos="0 0 0.01" mass="0.0325436" diaginertia="1.57185e-06 1.57185e-06 2.18862e-06"/>
                        <joint name="s1_j4_axial" type="slide" stiffness="5000" damping="250"/>
                        <joint name="s1_j4_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
                        <joint name="s1_j4_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
                        <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                        <geom size="0.017 0.01" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
                        <geom size="1e-05" contype="0" conaffinity="0" group="5" rgba="0 0 0 0" fluidcoef="0 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
                        <site name="s1_p4" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
                        <site name="s1_p4_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
                        <site name="s1_p4_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
                        <site name="s1_p4_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
                        <body name="s1_p4_drag0" pos="0 0 0.01">
                          <inertial pos="0 0 0" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
                        </body>
                        <body name="s1_p4_drag1" pos="0 0 0.01">
                          <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="1.0171e-09 1.0171e-09 1.00303e-12"/>
                        </body>
                        <body name="s1_p5" pos="0 0 0.02" gravcomp="0.968182">
                          <inertial pos="0 0 0.0442999" mass="0.147756" diaginertia="5.02432e-05 5.02432e-05 1.72011e-05"/>
                          <joint name="s1_j5_axial" type="slide" stiffness="5000" damping="250"/>
                          <joint name="s1_j5_bend_x" stiffness="0.385" damping="0.01925" axis="1 0 0"/>
                          <joint name="s1_j5_bend_y" stiffness="0.385" damping="0.01925" axis="0 1 0"/>
                          <geom size="0.017 0.0005" pos="0 0 0.01" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                          <geom size="0.017 0.005" pos="0 0 0.005" type="cylinder" contype="2" rgba="0.9 0.8 0.6 0.6" mass="0"/>
                          <geom size="0.017 0.0125" pos="0 0 0.0225" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
                          <geom size="0.0233021" pos="0 0 0.0583021" contype="2" rgba="0.45 0.45 0.45 1" fluidcoef="0.230351 0 0 0 0" fluidshape="ellipsoid" mass="0"/>
                          <site name="s1_p5" size="0.003" pos="0 0 0.01" rgba="1 1 1 1"/>
                          <site name="s1_p5_a0" size="0.002" pos="0 0.0105 0.01" rgba="0.85 0.25 0.2 1"/>
                          <site name="s1_p5_a1" size="0.002" pos="-0.00909327 -0.00525 0.01" rgba="0.2 0.4 0.85 1"/>
                          <site name="s1_p5_a2" size="0.002" pos="0.00909327 -0.00525 0.01" rgba="0.25 0.7 0.3 1"/>
                          <site name="tip" size="0.004" pos="0 0 0.035" rgba="1 0.8 0 1"/>
                          <body name="s1_p5_drag0" pos="0 0 0.0175">
                            <inertial pos="0 0 0" mass="1e-06" diaginertia="1.77992e-09 1.77992e-09 1.75529e-12"/>
                          </body>
                          <body name="s1_p5_drag1" pos="0 0 0.0175">
                            <inertial pos="0 0 0" quat="0.92388 0 0 0.382683" mass="1e-06" diaginertia="1.77992e-09 1.77992e-09 1.75529e-12"/>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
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
      <joint joint="s0_j1_bend_x" coef="0.0105"/>
      <joint joint="s0_j1_bend_y" coef="-6.4294e-19"/>
      <joint joint="s0_j2_axial" coef="1"/>
      <joint joint="s0_j2_bend_x" coef="0.0105"/>
      <joint joint="s0_j2_bend_y" coef="-6.4294e-19"/>
      <joint joint="s0_j3_axial" coef="1"/>
      <joint joint="s0_j3_bend_x" coef="0.0105"/>
      <joint joint="s0_j3_bend_y" coef="-6.4294e-19"/>
      <joint joint="s0_j4_axial" coef="1"/>
      <joint joint="s0_j4_bend_x" coef="0.0105"/>
      <joint joint="s0_j4_bend_y" coef="-6.4294e-19"/>
      <joint joint="s0_j5_axial" coef="1"/>
      <joint joint="s0_j5_bend_x" coef="0.0105"/>
      <joint joint="s0_j5_bend_y" coef="-6.4294e-19"/>
    </fixed>
    <fixed name="s0_a1" springlength="0">
      <joint joint="s0_j1_axial" coef="1"/>
      <joint joint="s0_j1_bend_x" coef="-0.00525"/>
      <joint joint="s0_j1_bend_y" coef="0.00909327"/>
      <joint joint="s0_j2_axial" coef="1"/>
      <joint joint="s0_j2_bend_x" coef="-0.00525"/>
      <joint joint="s0_j2_bend_y" coef="0.00909327"/>
      <joint joint="s0_j3_axial" coef="1"/>
      <joint joint="s0_j3_bend_x" coef="-0.00525"/>
      <joint joint="s0_j3_bend_y" coef="0.00909327"/>
      <joint joint="s0_j4_axial" coef="1"/>
      <joint joint="s0_j4_bend_x" coef="-0.00525"/>
      <joint joint="s0_j4_bend_y" coef="0.00909327"/>
      <joint joint="s0_j5_axial" coef="1"/>
      <joint joint="s0_j5_bend_x" coef="-0.00525"/>
      <joint joint="s0_j5_bend_y" coef="0.00909327"/>
    </fixed>
    <fixed name="s0_a2" springlength="0">
      <joint joint="s0_j1_axial" coef="1"/>
      <joint joint="s0_j1_bend_x" coef="-0.00525"/>
      <joint joint="s0_j1_bend_y" coef="-0.00909327"/>
      <joint joint="s0_j2_axial" coef="1"/>
      <joint joint="s0_j2_bend_x" coef="-0.00525"/>
      <joint joint="s0_j2_bend_y" coef="-0.00909327"/>
      <joint joint="s0_j3_axial" coef="1"/>
      <joint joint="s0_j3_bend_x" coef="-0.00525"/>
      <joint joint="s0_j3_bend_y" coef="-0.00909327"/>
      <joint joint="s0_j4_axial" coef="1"/>
      <joint joint="s0_j4_bend_x" coef="-0.00525"/>
      <joint joint="s0_j4_bend_y" coef="-0.00909327"/>
      <joint joint="s0_j5_axial" coef="1"/>
      <joint joint="s0_j5_bend_x" coef="-0.00525"/>
      <joint joint="s0_j5_bend_y" coef="-0.00909327"/>
    </fixed>
    <fixed name="s1_a0" springlength="0">
      <joint joint="s1_j1_axial" coef="1"/>
      <joint joint="s1_j1_bend_x" coef="0.0105"/>
      <joint joint="s1_j1_bend_y" coef="-6.4294e-19"/>
      <joint joint="s1_j2_axial" coef="1"/>
      <joint joint="s1_j2_bend_x" coef="0.0105"/>
      <joint joint="s1_j2_bend_y" coef="-6.4294e-19"/>
      <joint joint="s1_j3_axial" coef="1"/>
      <joint joint="s1_j3_bend_x" coef="0.0105"/>
      <joint joint="s1_j3_bend_y" coef="-6.4294e-19"/>
      <joint joint="s1_j4_axial" coef="1"/>
      <joint joint="s1_j4_bend_x" coef="0.0105"/>
      <joint joint="s1_j4_bend_y" coef="-6.4294e-19"/>
      <joint joint="s1_j5_axial" coef="1"/>
      <joint joint="s1_j5_bend_x" coef="0.0105"/>
      <joint joint="s1_j5_bend_y" coef="-6.4294e-19"/>
    </fixed>
    <fixed name="s1_a1" springlength="0">
      <joint joint="s1_j1_axial" coef="1"/>
      <joint joint="s1_j1_bend_x" coef="-0.00525"/>
      <joint joint="s1_j1_bend_y" coef="0.00909327"/>
      <joint joint="s1_j2_axial" coef="1"/>
      <joint joint="s1_j2_bend_x" coef="-0.00525"/>
      <joint joint="s1_j2_bend_y" coef="0.00909327"/>
      <joint joint="s1_j3_axial" coef="1"/>
      <joint joint="s1_j3_bend_x" coef="-0.00525"/>
      <joint joint="s1_j3_bend_y" coef="0.00909327"/>
      <joint joint="s1_j4_axial" coef="1"/>
      <joint joint="s1_j4_bend_x" coef="-0.00525"/>
      <joint joint="s1_j4_bend_y" coef="0.00909327"/>
      <joint joint="s1_j5_axial" coef="1"/>
      <joint joint="s1_j5_bend_x" coef="-0.00525"/>
      <joint joint="s1_j5_bend_y" coef="0.00909327"/>
    </fixed>
    <fixed name="s1_a2" springlength="0">
      <joint joint="s1_j1_axial" coef="1"/>
      <joint joint="s1_j1_bend_x" coef="-0.00525"/>
      <joint joint="s1_j1_bend_y" coef="-0.00909327"/>
      <joint joint="s1_j2_axial" coef="1"/>
      <joint joint="s1_j2_bend_x" coef="-0.00525"/>
      <joint joint="s1_j2_bend_y" coef="-0.00909327"/>
      <joint joint="s1_j3_axial" coef="1"/>
      <joint joint="s1_j3_bend_x" coef="-0.00525"/>
      <joint joint="s1_j3_bend_y" coef="-0.00909327"/>
      <joint joint="s1_j4_axial" coef="1"/>
      <joint joint="s1_j4_bend_x" coef="-0.00525"/>
      <joint joint="s1_j4_bend_y" coef="-0.00909327"/>
      <joint joint="s1_j5_axial" coef="1"/>
      <joint joint="s1_j5_bend_x" coef="-0.00525"/>
      <joint joint="s1_j5_bend_y" coef="-0.00909327"/>
    </fixed>
  </tendon>

  <actuator>
    <general name="s0_a0" tendon="s0_a0" ctrlrange="0 90000" ctrllimited="true" dyntype="filterexact" dynprm="0.1" gaintype="affine" gainprm="7.854e-05 -0.00098175"/>
    <general name="s0_a1" tendon="s0_a1" ctrlrange="0 90000" ctrllimited="true" dyntype="filterexact" dynprm="0.1" gaintype="affine" gainprm="7.854e-05 -0.00098175"/>
    <general name="s0_a2" tendon="s0_a2" ctrlrange="0 90000" ctrllimited="true" dyntype="filterexact" dynprm="0.1" gaintype="affine" gainprm="7.854e-05 -0.00098175"/>
    <general name="s1_a0" tendon="s1_a0" ctrlrange="0 90000" ctrllimited="true" dyntype="filterexact" dynprm="0.1" gaintype="affine" gainprm="7.854e-05 -0.00098175"/>
    <general name="s1_a1" tendon="s1_a1" ctrlrange="0 90000" ctrllimited="true" dyntype="filterexact" dynprm="0.1" gaintype="affine" gainprm="7.854e-05 -0.00098175"/>
    <general name="s1_a2" tendon="s1_a2" ctrlrange="0 90000" ctrllimited="true" dyntype="filterexact" dynprm="0.1" gaintype="affine" gainprm="7.854e-05 -0.00098175"/>
  </actuator>
</mujoco>
