# PhantomX-class hexapod in MuJoCo: model, physics, servos and tibia stance. The calibration of the phase
# control modulation (eq. 4-6) is configs/modulation/phantomx.yaml (--modulation).
name: phantomx
mjcf: phantomx.xml
timestep: 0.002          # physics step, seconds
substeps: 5              # physics steps per network step (dt = 0.01)
integrator: implicitfast
servo_kp: 15.0           # N m / rad (tracking checked: |q - p| stays within ~3 deg while walking)
servo_kv: 0.3            # N m s / rad
servo_force: 1.5         # N m, AX-12 class stall torque
# Standing pose. tibia 70 deg folds the tibia perpendicular to the femur (vertical at femur 0);
# with the femur at 0..-10 deg in stance the torso rides at ~10 cm. (At tibia 0 the tibia is only
# 20 deg bent from the femur line and the femur, which eq. 5 never pushes down in stance, sits
# lifted: the torso ended on the floor.)
tibia_stance: 70.0       # degrees
flip_tilt: 80.0          # degrees of torso tilt that count as a flipped (diverged) robot
