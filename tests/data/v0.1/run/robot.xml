<mujoco model="phantomx">
  <compiler angle="radian"/>

  <option integrator="implicitfast"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <default>
    <joint armature="0.0005" limited="true"/>
    <geom contype="2" conaffinity="0" rgba="0.25 0.25 0.28 1"/>
    <general forcelimited="true" forcerange="-1.5 1.5" input="pos" biastype="affine" gainprm="15" biasprm="0 -15 -0.3"/>
    <default class="coxa">
      <joint range="-60 60"/>
      <geom size="0.014 0 0" type="capsule"/>
    </default>
    <default class="femur">
      <joint range="-80 100" axis="0 1 0"/>
      <geom size="0.012 0 0" type="capsule" rgba="0.15 0.15 0.18 1"/>
    </default>
    <default class="tibia">
      <joint range="-70 90" axis="0 1 0"/>
      <geom size="0.008 0 0" type="capsule"/>
    </default>
    <default class="foot">
      <geom size="0.012 0 0" rgba="0.8 0.3 0.2 1"/>
    </default>
  </default>

  <asset>
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" rgb1="0.82 0.82 0.82" rgb2="0.62 0.62 0.62" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" texuniform="true"/>
  </asset>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" contype="1" conaffinity="2" material="grid"/>
    <light name="sun" pos="0 0 3" type="directional"/>
    <body name="torso" pos="0 0 0.14">
      <joint name="root" type="free" armature="0"/>
      <geom name="torso" size="0.12 0.065 0.025" type="box" rgba="0.55 0.58 0.62 1" mass="1.1"/>
      <camera name="track" quat="0.770365 0.509992 0.211246 0.319095" pos="0.55 -0.55 0.35" mode="trackcom"/>
      <body name="coxa1" pos="0.12 0.06 0.02" quat="0.92388 0 0 0.382683">
        <joint name="coxa1" class="coxa" range="-1.0472 1.0472"/>
        <geom name="coxa1" class="coxa" size="0.014 0.026" pos="0.026 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
        <body name="femur1" pos="0.052 0 0">
          <joint name="femur1" class="femur" range="-1.39626 1.74533"/>
          <geom name="femur1" class="femur" size="0.012 0.033" pos="0.033 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
          <body name="tibia1" pos="0.066 0 0" quat="0.984808 0 0.173648 0">
            <joint name="tibia1" class="tibia" range="-1.22173 1.5708"/>
            <geom name="tibia1" class="tibia" size="0.008 0.06" pos="0.06 0 0" quat="0.707107 0 -0.707107 0" mass="0.025"/>
            <geom name="foot1" class="foot" pos="0.12 0 0" mass="0.005"/>
          </body>
        </body>
      </body>
      <body name="coxa2" pos="0.12 -0.06 0.02" quat="0.92388 0 0 -0.382683">
        <joint name="coxa2" class="coxa" range="-1.0472 1.0472" axis="0 0 -1"/>
        <geom name="coxa2" class="coxa" size="0.014 0.026" pos="0.026 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
        <body name="femur2" pos="0.052 0 0">
          <joint name="femur2" class="femur" range="-1.39626 1.74533"/>
          <geom name="femur2" class="femur" size="0.012 0.033" pos="0.033 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
          <body name="tibia2" pos="0.066 0 0" quat="0.984808 0 0.173648 0">
            <joint name="tibia2" class="tibia" range="-1.22173 1.5708"/>
            <geom name="tibia2" class="tibia" size="0.008 0.06" pos="0.06 0 0" quat="0.707107 0 -0.707107 0" mass="0.025"/>
            <geom name="foot2" class="foot" pos="0.12 0 0" mass="0.005"/>
          </body>
        </body>
      </body>
      <body name="coxa3" pos="-0.12 0.06 0.02" quat="0.382683 0 0 0.92388">
        <joint name="coxa3" class="coxa" range="-1.0472 1.0472"/>
        <geom name="coxa3" class="coxa" size="0.014 0.026" pos="0.026 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
        <body name="femur3" pos="0.052 0 0">
          <joint name="femur3" class="femur" range="-1.39626 1.74533"/>
          <geom name="femur3" class="femur" size="0.012 0.033" pos="0.033 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
          <body name="tibia3" pos="0.066 0 0" quat="0.984808 0 0.173648 0">
            <joint name="tibia3" class="tibia" range="-1.22173 1.5708"/>
            <geom name="tibia3" class="tibia" size="0.008 0.06" pos="0.06 0 0" quat="0.707107 0 -0.707107 0" mass="0.025"/>
            <geom name="foot3" class="foot" pos="0.12 0 0" mass="0.005"/>
          </body>
        </body>
      </body>
      <body name="coxa4" pos="-0.12 -0.06 0.02" quat="0.382683 0 0 -0.92388">
        <joint name="coxa4" class="coxa" range="-1.0472 1.0472" axis="0 0 -1"/>
        <geom name="coxa4" class="coxa" size="0.014 0.026" pos="0.026 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
        <body name="femur4" pos="0.052 0 0">
          <joint name="femur4" class="femur" range="-1.39626 1.74533"/>
          <geom name="femur4" class="femur" size="0.012 0.033" pos="0.033 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
          <body name="tibia4" pos="0.066 0 0" quat="0.984808 0 0.173648 0">
            <joint name="tibia4" class="tibia" range="-1.22173 1.5708"/>
            <geom name="tibia4" class="tibia" size="0.008 0.06" pos="0.06 0 0" quat="0.707107 0 -0.707107 0" mass="0.025"/>
            <geom name="foot4" class="foot" pos="0.12 0 0" mass="0.005"/>
          </body>
        </body>
      </body>
      <body name="coxa5" pos="0 0.065 0.02" quat="0.707107 0 0 0.707107">
        <joint name="coxa5" class="coxa" range="-1.0472 1.0472"/>
        <geom name="coxa5" class="coxa" size="0.014 0.026" pos="0.026 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
        <body name="femur5" pos="0.052 0 0">
          <joint name="femur5" class="femur" range="-1.39626 1.74533"/>
          <geom name="femur5" class="femur" size="0.012 0.033" pos="0.033 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
          <body name="tibia5" pos="0.066 0 0" quat="0.984808 0 0.173648 0">
            <joint name="tibia5" class="tibia" range="-1.22173 1.5708"/>
            <geom name="tibia5" class="tibia" size="0.008 0.06" pos="0.06 0 0" quat="0.707107 0 -0.707107 0" mass="0.025"/>
            <geom name="foot5" class="foot" pos="0.12 0 0" mass="0.005"/>
          </body>
        </body>
      </body>
      <body name="coxa6" pos="0 -0.065 0.02" quat="0.707107 0 0 -0.707107">
        <joint name="coxa6" class="coxa" range="-1.0472 1.0472" axis="0 0 -1"/>
        <geom name="coxa6" class="coxa" size="0.014 0.026" pos="0.026 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
        <body name="femur6" pos="0.052 0 0">
          <joint name="femur6" class="femur" range="-1.39626 1.74533"/>
          <geom name="femur6" class="femur" size="0.012 0.033" pos="0.033 0 0" quat="0.707107 0 -0.707107 0" mass="0.06"/>
          <body name="tibia6" pos="0.066 0 0" quat="0.984808 0 0.173648 0">
            <joint name="tibia6" class="tibia" range="-1.22173 1.5708"/>
            <geom name="tibia6" class="tibia" size="0.008 0.06" pos="0.06 0 0" quat="0.707107 0 -0.707107 0" mass="0.025"/>
            <geom name="foot6" class="foot" pos="0.12 0 0" mass="0.005"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="coxa1" class="coxa" joint="coxa1"/>
    <general name="coxa2" class="coxa" joint="coxa2"/>
    <general name="coxa3" class="coxa" joint="coxa3"/>
    <general name="coxa4" class="coxa" joint="coxa4"/>
    <general name="coxa5" class="coxa" joint="coxa5"/>
    <general name="coxa6" class="coxa" joint="coxa6"/>
    <general name="femur1" class="femur" joint="femur1"/>
    <general name="femur2" class="femur" joint="femur2"/>
    <general name="femur3" class="femur" joint="femur3"/>
    <general name="femur4" class="femur" joint="femur4"/>
    <general name="femur5" class="femur" joint="femur5"/>
    <general name="femur6" class="femur" joint="femur6"/>
    <general name="tibia1" class="tibia" joint="tibia1"/>
    <general name="tibia2" class="tibia" joint="tibia2"/>
    <general name="tibia3" class="tibia" joint="tibia3"/>
    <general name="tibia4" class="tibia" joint="tibia4"/>
    <general name="tibia5" class="tibia" joint="tibia5"/>
    <general name="tibia6" class="tibia" joint="tibia6"/>
  </actuator>

  <sensor>
    <contact geom1="foot1" geom2="floor" reduce="mindist" name="touch1"/>
    <contact geom1="foot2" geom2="floor" reduce="mindist" name="touch2"/>
    <contact geom1="foot3" geom2="floor" reduce="mindist" name="touch3"/>
    <contact geom1="foot4" geom2="floor" reduce="mindist" name="touch4"/>
    <contact geom1="foot5" geom2="floor" reduce="mindist" name="touch5"/>
    <contact geom1="foot6" geom2="floor" reduce="mindist" name="touch6"/>
  </sensor>
</mujoco>
