<mujoco model="003-arm">
  <compiler angle="radian"/>

  <option gravity="0 0 -9.80665" jacobian="dense">
    <flag contact="disable" autoreset="disable"/>
  </option>

  <worldbody>
    <geom name="mount" size="0.06 0.03 0.01" pos="0 0 0.512" type="box" contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
    <camera name="side" quat="0.707107 0.707107 0 0" pos="0 -0.85 0.375"/>
    <light name="key" pos="0.6 -0.8 1.3" dir="-0.425628 0.59588 -0.681005"/>
    <body name="s0_p0" pos="0 0 0.5" quat="0 1 0 0" gravcomp="0.000702486">
      <inertial pos="0 0 0.000952775" mass="0.0132514" diaginertia="1.09685e-06 1.09685e-06 2.00589e-06"/>
      <joint name="base" type="free" stiffness="250000000" armature="1000" damping="1000000"/>
      <geom size="0.019 0.001" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
      <geom size="0.005 0.00625" pos="0 0.012 0.00625" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
      <geom size="0.005 0.00625" pos="-0.0103923 -0.006 0.00625" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
      <geom size="0.005 0.00625" pos="0.0103923 -0.006 0.00625" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
      <geom size="0.00075 0.00625" pos="0 0 0.00625" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
      <site name="s0_p0" size="0.003" rgba="1 1 1 1"/>
      <site name="s0_p0_a0" size="0.002" pos="0 0.012 0" rgba="0.85 0.25 0.2 1"/>
      <site name="s0_p0_a1" size="0.002" pos="-0.0103923 -0.006 0" rgba="0.2 0.4 0.85 1"/>
      <site name="s0_p0_a2" size="0.002" pos="0.0103923 -0.006 0" rgba="0.25 0.7 0.3 1"/>
      <body name="s0_p1" pos="0 0 0.0125" gravcomp="0.00262239">
        <inertial pos="0 0 0.0125" mass="0.00627451" diaginertia="7.19904e-07 7.19904e-07 1.01758e-06"/>
        <joint name="s0_j1_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
        <joint name="s0_j1_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
        <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
        <geom size="0.005 0.0125" pos="0 0.012 0.0125" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
        <geom size="0.005 0.0125" pos="-0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
        <geom size="0.005 0.0125" pos="0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
        <geom size="0.00075 0.0125" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
        <site name="s0_p1" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
        <site name="s0_p1_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
        <site name="s0_p1_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
        <site name="s0_p1_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
        <body name="s0_p2" pos="0 0 0.025" gravcomp="0.00262239">
          <inertial pos="0 0 0.0125" mass="0.00627451" diaginertia="7.19904e-07 7.19904e-07 1.01758e-06"/>
          <joint name="s0_j2_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
          <joint name="s0_j2_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
          <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
          <geom size="0.005 0.0125" pos="0 0.012 0.0125" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
          <geom size="0.005 0.0125" pos="-0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
          <geom size="0.005 0.0125" pos="0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
          <geom size="0.00075 0.0125" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
          <site name="s0_p2" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
          <site name="s0_p2_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
          <site name="s0_p2_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
          <site name="s0_p2_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
          <body name="s0_p3" pos="0 0 0.025" gravcomp="0.00262239">
            <inertial pos="0 0 0.0125" mass="0.00627451" diaginertia="7.19904e-07 7.19904e-07 1.01758e-06"/>
            <joint name="s0_j3_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
            <joint name="s0_j3_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
            <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
            <geom size="0.005 0.0125" pos="0 0.012 0.0125" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
            <geom size="0.005 0.0125" pos="-0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
            <geom size="0.005 0.0125" pos="0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
            <geom size="0.00075 0.0125" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
            <site name="s0_p3" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
            <site name="s0_p3_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
            <site name="s0_p3_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
            <site name="s0_p3_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
            <body name="s0_p4" pos="0 0 0.025" gravcomp="0.00262239">
              <inertial pos="0 0 0.0125" mass="0.00627451" diaginertia="7.19904e-07 7.19904e-07 1.01758e-06"/>
              <joint name="s0_j4_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
              <joint name="s0_j4_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
              <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
              <geom size="0.005 0.0125" pos="0 0.012 0.0125" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
              <geom size="0.005 0.0125" pos="-0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
              <geom size="0.005 0.0125" pos="0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
              <geom size="0.00075 0.0125" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
              <site name="s0_p4" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
              <site name="s0_p4_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
              <site name="s0_p4_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
              <site name="s0_p4_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
              <body name="s0_p5" pos="0 0 0.025" gravcomp="0.00262239">
                <inertial pos="0 0 0.0125" mass="0.00627451" diaginertia="7.19904e-07 7.19904e-07 1.01758e-06"/>
                <joint name="s0_j5_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
                <joint name="s0_j5_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
                <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                <geom size="0.005 0.0125" pos="0 0.012 0.0125" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
                <geom size="0.005 0.0125" pos="-0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
                <geom size="0.005 0.0125" pos="0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
                <geom size="0.00075 0.0125" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
                <site name="s0_p5" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
                <site name="s0_p5_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
                <site name="s0_p5_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
                <site name="s0_p5_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
                <body name="s0_p6" pos="0 0 0.025" gravcomp="0.00262239">
                  <inertial pos="0 0 0.0125" mass="0.00627451" diaginertia="7.19904e-07 7.19904e-07 1.01758e-06"/>
                  <joint name="s0_j6_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
                  <joint name="s0_j6_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
                  <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                  <geom size="0.005 0.0125" pos="0 0.012 0.0125" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
                  <geom size="0.005 0.0125" pos="-0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
                  <geom size="0.005 0.0125" pos="0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
                  <geom size="0.00075 0.0125" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
                  <site name="s0_p6" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
                  <site name="s0_p6_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
                  <site name="s0_p6_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
                  <site name="s0_p6_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
                  <body name="s0_p7" pos="0 0 0.025" gravcomp="0.00262239">
                    <inertial pos="0 0 0.0125" mass="0.00627451" diaginertia="7.19904e-07 7.19904e-07 1.01758e-06"/>
                    <joint name="s0_j7_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
                    <joint name="s0_j7_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
                    <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                    <geom size="0.005 0.0125" pos="0 0.012 0.0125" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
                    <geom size="0.005 0.0125" pos="-0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
                    <geom size="0.005 0.0125" pos="0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
                    <geom size="0.00075 0.0125" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
                    <site name="s0_p7" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
                    <site name="s0_p7_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
                    <site name="s0_p7_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
                    <site name="s0_p7_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
                    <body name="s0_p8" pos="0 0 0.025" gravcomp="0.00262239">
                      <inertial pos="0 0 0.0125" mass="0.00627451" diaginertia="7.19904e-07 7.19904e-07 1.01758e-06"/>
                      <joint name="s0_j8_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
                      <joint name="s0_j8_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
                      <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                      <geom size="0.005 0.0125" pos="0 0.012 0.0125" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
                      <geom size="0.005 0.0125" pos="-0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
                      <geom size="0.005 0.0125" pos="0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
                      <geom size="0.00075 0.0125" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
                      <site name="s0_p8" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
                      <site name="s0_p8_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
                      <site name="s0_p8_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
                      <site name="s0_p8_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
                      <body name="s0_p9" pos="0 0 0.025" gravcomp="0.00262239">
                        <inertial pos="0 0 0.0125" mass="0.00627451" diaginertia="7.19904e-07 7.19904e-07 1.01758e-06"/>
                        <joint name="s0_j9_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
                        <joint name="s0_j9_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
                        <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                        <geom size="0.005 0.0125" pos="0 0.012 0.0125" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
                        <geom size="0.005 0.0125" pos="-0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
                        <geom size="0.005 0.0125" pos="0.0103923 -0.006 0.0125" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
                        <geom size="0.00075 0.0125" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
                        <site name="s0_p9" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
                        <site name="s0_p9_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
                        <site name="s0_p9_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
                        <site name="s0_p9_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
                        <body name="s0_p10" pos="0 0 0.025" gravcomp="0.000702486">
                          <inertial pos="0 0 0.0115472" mass="0.0132514" diaginertia="1.09685e-06 1.09685e-06 2.00589e-06"/>
                          <joint name="s0_j10_bend_x" stiffness="1.2624" damping="0.08904" axis="1 0 0"/>
                          <joint name="s0_j10_bend_y" stiffness="1.2624" damping="0.08904" axis="0 1 0"/>
                          <geom size="0.019 0.001" pos="0 0 0.0125" type="cylinder" contype="2" rgba="0.75 0.75 0.72 1" mass="0"/>
                          <geom size="0.005 0.00625" pos="0 0.012 0.00625" type="cylinder" contype="2" rgba="0.85 0.25 0.2 1" mass="0"/>
                          <geom size="0.005 0.00625" pos="-0.0103923 -0.006 0.00625" type="cylinder" contype="2" rgba="0.2 0.4 0.85 1" mass="0"/>
                          <geom size="0.005 0.00625" pos="0.0103923 -0.006 0.00625" type="cylinder" contype="2" rgba="0.25 0.7 0.3 1" mass="0"/>
                          <geom size="0.00075 0.00625" pos="0 0 0.00625" type="cylinder" contype="2" rgba="0.45 0.45 0.45 1" mass="0"/>
                          <site name="s0_p10" size="0.003" pos="0 0 0.0125" rgba="1 1 1 1"/>
                          <site name="s0_p10_a0" size="0.002" pos="0 0.012 0.0125" rgba="0.85 0.25 0.2 1"/>
                          <site name="s0_p10_a1" size="0.002" pos="-0.0103923 -0.006 0.0125" rgba="0.2 0.4 0.85 1"/>
                          <site name="s0_p10_a2" size="0.002" pos="0.0103923 -0.006 0.0125" rgba="0.25 0.7 0.3 1"/>
                          <site name="tip" size="0.004" pos="0 0 0.0125" rgba="1 0.8 0 1"/>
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
      <joint joint="s0_j1_bend_x" coef="0.012"/>
      <joint joint="s0_j1_bend_y" coef="-7.34788e-19"/>
      <joint joint="s0_j2_bend_x" coef="0.012"/>
      <joint joint="s0_j2_bend_y" coef="-7.34788e-19"/>
      <joint joint="s0_j3_bend_x" coef="0.012"/>
      <joint joint="s0_j3_bend_y" coef="-7.34788e-19"/>
      <joint joint="s0_j4_bend_x" coef="0.012"/>
      <joint joint="s0_j4_bend_y" coef="-7.34788e-19"/>
      <joint joint="s0_j5_bend_x" coef="0.012"/>
      <joint joint="s0_j5_bend_y" coef="-7.34788e-19"/>
      <joint joint="s0_j6_bend_x" coef="0.012"/>
      <joint joint="s0_j6_bend_y" coef="-7.34788e-19"/>
      <joint joint="s0_j7_bend_x" coef="0.012"/>
      <joint joint="s0_j7_bend_y" coef="-7.34788e-19"/>
      <joint joint="s0_j8_bend_x" coef="0.012"/>
      <joint joint="s0_j8_bend_y" coef="-7.34788e-19"/>
      <joint joint="s0_j9_bend_x" coef="0.012"/>
      <joint joint="s0_j9_bend_y" coef="-7.34788e-19"/>
      <joint joint="s0_j10_bend_x" coef="0.012"/>
      <joint joint="s0_j10_bend_y" coef="-7.34788e-19"/>
    </fixed>
    <fixed name="s0_a1" springlength="0">
      <joint joint="s0_j1_bend_x" coef="-0.006"/>
      <joint joint="s0_j1_bend_y" coef="0.0103923"/>
      <joint joint="s0_j2_bend_x" coef="-0.006"/>
      <joint joint="s0_j2_bend_y" coef="0.0103923"/>
      <joint joint="s0_j3_bend_x" coef="-0.006"/>
      <joint joint="s0_j3_bend_y" coef="0.0103923"/>
      <joint joint="s0_j4_bend_x" coef="-0.006"/>
      <joint joint="s0_j4_bend_y" coef="0.0103923"/>
      <joint joint="s0_j5_bend_x" coef="-0.006"/>
      <joint joint="s0_j5_bend_y" coef="0.0103923"/>
      <joint joint="s0_j6_bend_x" coef="-0.006"/>
      <joint joint="s0_j6_bend_y" coef="0.0103923"/>
      <joint joint="s0_j7_bend_x" coef="-0.006"/>
      <joint joint="s0_j7_bend_y" coef="0.0103923"/>
      <joint joint="s0_j8_bend_x" coef="-0.006"/>
      <joint joint="s0_j8_bend_y" coef="0.0103923"/>
      <joint joint="s0_j9_bend_x" coef="-0.006"/>
      <joint joint="s0_j9_bend_y" coef="0.0103923"/>
      <joint joint="s0_j10_bend_x" coef="-0.006"/>
      <joint joint="s0_j10_bend_y" coef="0.0103923"/>
    </fixed>
    <fixed name="s0_a2" springlength="0">
      <joint joint="s0_j1_bend_x" coef="-0.006"/>
      <joint joint="s0_j1_bend_y" coef="-0.0103923"/>
      <joint joint="s0_j2_bend_x" coef="-0.006"/>
      <joint joint="s0_j2_bend_y" coef="-0.0103923"/>
      <joint joint="s0_j3_bend_x" coef="-0.006"/>
      <joint joint="s0_j3_bend_y" coef="-0.0103923"/>
      <joint joint="s0_j4_bend_x" coef="-0.006"/>
      <joint joint="s0_j4_bend_y" coef="-0.0103923"/>
      <joint joint="s0_j5_bend_x" coef="-0.006"/>
      <joint joint="s0_j5_bend_y" coef="-0.0103923"/>
      <joint joint="s0_j6_bend_x" coef="-0.006"/>
      <joint joint="s0_j6_bend_y" coef="-0.0103923"/>
      <joint joint="s0_j7_bend_x" coef="-0.006"/>
      <joint joint="s0_j7_bend_y" coef="-0.0103923"/>
      <joint joint="s0_j8_bend_x" coef="-0.006"/>
      <joint joint="s0_j8_bend_y" coef="-0.0103923"/>
      <joint joint="s0_j9_bend_x" coef="-0.006"/>
      <joint joint="s0_j9_bend_y" coef="-0.0103923"/>
      <joint joint="s0_j10_bend_x" coef="-0.006"/>
      <joint joint="s0_j10_bend_y" coef="-0.0103923"/>
    </fixed>
  </tendon>

  <actuator>
    <general name="s0_a0" tendon="s0_a0" ctrlrange="0 300000" ctrllimited="true" dyntype="filterexact" dynprm="0.1" gaintype="affine" gainprm="-0.00013 -0.00208"/>
    <general name="s0_a1" tendon="s0_a1" ctrlrange="0 300000" ctrllimited="true" dyntype="filterexact" dynprm="0.1" gaintype="affine" gainprm="-0.00013 -0.00208"/>
    <general name="s0_a2" tendon="s0_a2" ctrlrange="0 300000" ctrllimited="true" dyntype="filterexact" dynprm="0.1" gaintype="affine" gainprm="-0.00013 -0.00208"/>
  </actuator>
</mujoco>
