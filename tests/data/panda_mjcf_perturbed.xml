<mujoco model="panda">
  <!-- The panda URDF compiled by MuJoCo; every body's mass and rotational inertia scaled by a factor in [0.8, 1.2] (seed 20), armature 0.1 kg m^2 on the arm joints. Written by tests/data/make_panda_mjcf.py -->
  <compiler angle="radian" />
  <worldbody>
    <body name="panda_link1" pos="0 0 0.333">
      <inertial pos="0.003875 0.002081 -0.04762" quat="0.711549 0.00634354 -0.0131122 0.702485" mass="4.53341119" diaginertia="0.69614716 0.692502694 0.00839207712" />
      <joint name="panda_joint1" range="-2.8973 2.8973" actuatorfrcrange="-87 87" damping="0.003" armature="0.1" />
      <body name="panda_link2" quat="0.707107 -0.707107 0 0">
        <inertial pos="-0.003141 -0.02872 0.003495" quat="-0.168175 0.828366 -0.122878 0.520027" mass="0.549038254" diaginertia="0.0313132384 0.0285560274 0.00275897675" />
        <joint name="panda_joint2" range="-1.7628 1.7628" actuatorfrcrange="-87 87" damping="0.003" armature="0.1" />
        <body name="panda_link3" pos="0 -0.316 0" quat="0.707107 0.707107 0 0">
          <inertial pos="0.027518 0.039252 -0.066502" quat="0.662769 -0.00678333 0.252053 0.705096" mass="3.11129645" diaginertia="0.0343903766 0.0343720633 0.00103279518" />
          <joint name="panda_joint3" range="-2.8973 2.8973" actuatorfrcrange="-87 87" damping="0.003" armature="0.1" />
          <body name="panda_link4" pos="0.0825 0 0" quat="0.707107 0.707107 0 0">
            <inertial pos="-0.05317 0.104419 0.027454" quat="0.65058 0.529822 -0.0962034 0.535518" mass="3.01235301" diaginertia="0.0417597787 0.0336235763 0.0126858724" />
            <joint name="panda_joint4" range="-3.0718 -0.0698" actuatorfrcrange="-87 87" damping="0.003" armature="0.1" />
            <body name="panda_link5" pos="-0.0825 0.384 0" quat="0.707107 -0.707107 0 0">
              <inertial pos="-0.011953 0.041065 -0.038437" quat="0.987313 -0.0121953 0.0719187 -0.141037" mass="1.32111701" diaginertia="0.0360079638 0.0282609012 0.00786946764" />
              <joint name="panda_joint5" range="-2.8973 2.8973" actuatorfrcrange="-12 12" damping="0.003" armature="0.1" />
              <body name="panda_link6" quat="0.707107 0.707107 0 0">
                <inertial pos="0.060149 -0.014117 -0.010517" quat="0.101075 0.59332 0.0287227 0.798079" mass="1.76000522" diaginertia="0.00530636859 0.00391465882 0.00145117841" />
                <joint name="panda_joint6" range="-0.0175 3.7525" actuatorfrcrange="-12 12" damping="0.003" armature="0.1" />
                <body name="panda_link7" pos="0.088 0 0" quat="0.707107 0.707107 0 0">
                  <inertial pos="0.0017561 0.0013882 0.0991564" quat="0.992397 -0.0644967 0.0392759 0.0971893" mass="1.34937693" diaginertia="0.0137152407 0.0116301221 0.00537718777" />
                  <joint name="panda_joint7" range="-2.8973 2.8973" actuatorfrcrange="-12 12" damping="0.003" armature="0.1" />
                  <frame pos="0 0 0.107">
                    <frame quat="0.92388 0 0 -0.382683">
                      <body name="panda_leftfinger" pos="0 0 0.0584">
                        <inertial pos="0 0 0" mass="0.0123155134" diaginertia="2.66710137e-06 2.66710137e-06 8.42242539e-07" />
                        <joint name="panda_finger_joint1" type="slide" range="0 0.04" actuatorfrcrange="-100 100" damping="0.3" axis="0 1 0" />
                      </body>
                      <body name="panda_rightfinger" pos="0 0 0.0584">
                        <inertial pos="0 0 0" mass="0.016879832" diaginertia="1.90472303e-06 1.90472303e-06 6.01491484e-07" />
                        <joint name="panda_finger_joint2" type="slide" range="0 0.04" actuatorfrcrange="-100 100" damping="0.3" axis="0 -1 0" />
                      </body>
                      <frame pos="0 0 0.1034" />
                    </frame>
                  </frame>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="panda_finger_joint2" joint2="panda_finger_joint1" />
  </equality>
</mujoco>
