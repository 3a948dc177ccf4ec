<!--
  PhantomX-class hexapod (cpgctl). Units: metres, kilograms, degrees (compiler angle="degree").
  x forward, y left, z up. Legs (protocol §1): 1 front left, 2 front right, 3 hind left, 4 hind right,
  5 middle left, 6 middle right. Names: joints / actuators coxaK, femurK, tibiaK; geoms footK.

  Sign convention is in the joint axes (no sign arrays needed anywhere):
    coxaK  (axis +z on left legs, -z on right legs): positive = retraction, the foot moves backward (-x).
    femurK (axis +y of the leg frame, whose x points outward): positive = descend, the foot moves down;
           0 = femur horizontal.
    tibiaK (same axis as the femur): positive = the knee folds further (foot moves down/inward);
           0 = the stance: with femur at +40 deg the tibia points 60 deg below horizontal
           (30 deg outward from vertical); the tibia frame is built 20 deg down from the femur line.
  Torso box 0.24 x 0.13 x 0.05 m, 1.1 kg; per leg coxa 0.052 m / 0.06 kg, femur 0.066 m / 0.06 kg,
  tibia 0.12 m to the foot centre / 0.025 kg + foot sphere r 0.012 m / 0.005 kg; 2.0 kg in all.
  Coxa axes 0.02 m above the torso centre, at (+-0.12, +-0.06) pointing 45 deg out (front, hind)
  and at (0, +-0.065) pointing sideways (middle).
  Standing pose coxa 0, femur +40, tibia 0 puts the torso centre at about 0.134 m.
  touchK: contact sensor foot K / floor, data "found" (number of contacts, > 0 = touching).
  Legs collide only with the floor (contype 2 / conaffinity 0 against the floor's conaffinity 2).
  Actuator kp / kv / forcerange are overwritten at load from the robot config.
-->
<mujoco model="phantomx">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512" rgb1="0.82 0.82 0.82" rgb2="0.62 0.62 0.62"/>
    <material name="grid" texture="grid" texrepeat="8 8" texuniform="true"/>
  </asset>

  <default>
    <joint type="hinge" limited="true" armature="0.0005"/>
    <geom contype="2" conaffinity="0" friction="1 0.005 0.0001" rgba="0.25 0.25 0.28 1"/>
    <position kp="15" kv="0.3" forcelimited="true" forcerange="-1.5 1.5" inheritrange="1"/>
    <default class="coxa">
      <joint range="-60 60"/>
      <geom type="capsule" fromto="0 0 0 0.052 0 0" size="0.014" mass="0.06"/>
    </default>
    <default class="femur">
      <joint axis="0 1 0" range="-80 100"/>
      <geom type="capsule" fromto="0 0 0 0.066 0 0" size="0.012" mass="0.06" rgba="0.15 0.15 0.18 1"/>
    </default>
    <default class="tibia">
      <joint axis="0 1 0" range="-70 90"/>
      <geom type="capsule" fromto="0 0 0 0.12 0 0" size="0.008" mass="0.025"/>
    </default>
    <default class="foot">
      <geom type="sphere" pos="0.12 0 0" size="0.012" mass="0.005" rgba="0.8 0.3 0.2 1"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="2"/>
    <body name="torso" pos="0 0 0.14">
      <freejoint name="root"/>
      <camera name="track" mode="trackcom" pos="0.55 -0.55 0.35" xyaxes="1 1 0 -0.3 0.3 1"/>
      <geom name="torso" type="box" size="0.12 0.065 0.025" mass="1.1" rgba="0.55 0.58 0.62 1"/>
      <!-- leg 1: front left -->
      <body name="coxa1" pos="0.12 0.06 0.02" euler="0 0 45">
        <joint name="coxa1" class="coxa" axis="0 0 1"/>
        <geom name="coxa1" class="coxa"/>
        <body name="femur1" pos="0.052 0 0">
          <joint name="femur1" class="femur"/>
          <geom name="femur1" class="femur"/>
          <body name="tibia1" pos="0.066 0 0" euler="0 20 0">
            <joint name="tibia1" class="tibia"/>
            <geom name="tibia1" class="tibia"/>
            <geom name="foot1" class="foot"/>
          </body>
        </body>
      </body>
      <!-- leg 2: front right -->
      <body name="coxa2" pos="0.12 -0.06 0.02" euler="0 0 -45">
        <joint name="coxa2" class="coxa" axis="0 0 -1"/>
        <geom name="coxa2" class="coxa"/>
        <body name="femur2" pos="0.052 0 0">
          <joint name="femur2" class="femur"/>
          <geom name="femur2" class="femur"/>
          <body name="tibia2" pos="0.066 0 0" euler="0 20 0">
            <joint name="tibia2" class="tibia"/>
            <geom name="tibia2" class="tibia"/>
            <geom name="foot2" class="foot"/>
          </body>
        </body>
      </body>
      <!-- leg 3: hind left -->
      <body name="coxa3" pos="-0.12 0.06 0.02" euler="0 0 135">
        <joint name="coxa3" class="coxa" axis="0 0 1"/>
        <geom name="coxa3" class="coxa"/>
        <body name="femur3" pos="0.052 0 0">
          <joint name="femur3" class="femur"/>
          <geom name="femur3" class="femur"/>
          <body name="tibia3" pos="0.066 0 0" euler="0 20 0">
            <joint name="tibia3" class="tibia"/>
            <geom name="tibia3" class="tibia"/>
            <geom name="foot3" class="foot"/>
          </body>
        </body>
      </body>
      <!-- leg 4: hind right -->
      <body name="coxa4" pos="-0.12 -0.06 0.02" euler="0 0 -135">
        <joint name="coxa4" class="coxa" axis="0 0 -1"/>
        <geom name="coxa4" class="coxa"/>
        <body name="femur4" pos="0.052 0 0">
          <joint name="femur4" class="femur"/>
          <geom name="femur4" class="femur"/>
          <body name="tibia4" pos="0.066 0 0" euler="0 20 0">
            <joint name="tibia4" class="tibia"/>
            <geom name="tibia4" class="tibia"/>
            <geom name="foot4" class="foot"/>
          </body>
        </body>
      </body>
      <!-- leg 5: middle left -->
      <body name="coxa5" pos="0 0.065 0.02" euler="0 0 90">
        <joint name="coxa5" class="coxa" axis="0 0 1"/>
        <geom name="coxa5" class="coxa"/>
        <body name="femur5" pos="0.052 0 0">
          <joint name="femur5" class="femur"/>
          <geom name="femur5" class="femur"/>
          <body name="tibia5" pos="0.066 0 0" euler="0 20 0">
            <joint name="tibia5" class="tibia"/>
            <geom name="tibia5" class="tibia"/>
            <geom name="foot5" class="foot"/>
          </body>
        </body>
      </body>
      <!-- leg 6: middle right -->
      <body name="coxa6" pos="0 -0.065 0.02" euler="0 0 -90">
        <joint name="coxa6" class="coxa" axis="0 0 -1"/>
        <geom name="coxa6" class="coxa"/>
        <body name="femur6" pos="0.052 0 0">
          <joint name="femur6" class="femur"/>
          <geom name="femur6" class="femur"/>
          <body name="tibia6" pos="0.066 0 0" euler="0 20 0">
            <joint name="tibia6" class="tibia"/>
            <geom name="tibia6" class="tibia"/>
            <geom name="foot6" class="foot"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="coxa1" class="coxa" joint="coxa1"/>
    <position name="coxa2" class="coxa" joint="coxa2"/>
    <position name="coxa3" class="coxa" joint="coxa3"/>
    <position name="coxa4" class="coxa" joint="coxa4"/>
    <position name="coxa5" class="coxa" joint="coxa5"/>
    <position name="coxa6" class="coxa" joint="coxa6"/>
    <position name="femur1" class="femur" joint="femur1"/>
    <position name="femur2" class="femur" joint="femur2"/>
    <position name="femur3" class="femur" joint="femur3"/>
    <position name="femur4" class="femur" joint="femur4"/>
    <position name="femur5" class="femur" joint="femur5"/>
    <position name="femur6" class="femur" joint="femur6"/>
    <position name="tibia1" class="tibia" joint="tibia1"/>
    <position name="tibia2" class="tibia" joint="tibia2"/>
    <position name="tibia3" class="tibia" joint="tibia3"/>
    <position name="tibia4" class="tibia" joint="tibia4"/>
    <position name="tibia5" class="tibia" joint="tibia5"/>
    <position name="tibia6" class="tibia" joint="tibia6"/>
  </actuator>

  <sensor>
    <contact name="touch1" geom1="foot1" geom2="floor" data="found" num="1" reduce="mindist"/>
    <contact name="touch2" geom1="foot2" geom2="floor" data="found" num="1" reduce="mindist"/>
    <contact name="touch3" geom1="foot3" geom2="floor" data="found" num="1" reduce="mindist"/>
    <contact name="touch4" geom1="foot4" geom2="floor" data="found" num="1" reduce="mindist"/>
    <contact name="touch5" geom1="foot5" geom2="floor" data="found" num="1" reduce="mindist"/>
    <contact name="touch6" geom1="foot6" geom2="floor" data="found" num="1" reduce="mindist"/>
  </sensor>
</mujoco>
