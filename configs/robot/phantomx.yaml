# PhantomX-class hexapod in MuJoCo and the calibration of the phase control modulation (eq. 4-6).
name: phantomx
mjcf: phantomx.xml
timestep: 0.002          # physics step, seconds
substeps: 5              # physics steps per network step (dt = 0.01)
integrator: implicitfast
servo_kp: 15.0           # N m / rad
servo_kv: 0.3            # N m s / rad
servo_force: 1.5         # N m, AX-12 class stall torque
tibia_stance: 0.0        # degrees
p_rest: {coxa: 0.0, femur: 40.0}     # degrees; femur rest = standing pose (SPEC 9)
gain: {coxa: 0.75, femur: 0.25}      # p advances G * nu degrees per network step (SPEC 5, 9)
sigma_e: {coxa: 1.5, femur: 3.0}     # paper's extensor gains
sigma_f: {coxa: -1.5, femur: -3.0}   # sigma_f = -sigma_e (SPEC 1)
theta1: 0.006666666666666667         # 1/150
theta2: 0.008
flip_tilt: 80.0          # degrees of torso tilt that count as a flipped (diverged) robot
