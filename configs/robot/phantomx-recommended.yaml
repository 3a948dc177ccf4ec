# The recommended tripod's robot (issue 23, research/recommended/README.md): phantomx-femur-peak.yaml (femur peak
# threshold kappa 0.6: every leg steps once per cycle) with the femur rest back at phantomx's +20 deg, and the
# stride from the coxa instead: coxa gain 0.8 -> 1.0 and coxa sigma_e = -sigma_f 1.5 -> 2.0 (eq. 4).
# Why: at rest 0 the stance foot's contact is marginal (raw contact chatters, 1.56 touch-downs per cycle), so after
# the phase shift touch and desc report the body's rocking instead of each leg's phase and the proposed controller
# locks 45 % of the way (13-17 deg); at +20 the contact stays firm and it re-synchronises (0.2-0.8 deg), but walks
# at 6.1-6.9 cm/s whatever the coxa gain; the larger coxa sigma gives 8.4 cm/s (chosen on seeds 10, 11).
name: phantomx-recommended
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
# Resting position of eq. 6 = the standing pose (protocol §5, 9). Coxa 0 = leg perpendicular-ish to the
# body line. Femur +20 (down): in stance the extensor is cut by touch (eq. 5), so the femur settles
# where theta2 * (p_rest - p) balances the flexor tail, about 20 deg above p_rest, i.e. at 0..-10 deg.
p_rest: {coxa: 0.0, femur: 20.0}     # degrees (phantomx-femur-peak: 0; see the head of this file)
# Joint-unit scale of eq. 6: p[t+1] = p[t] + G * nu[t] degrees per network step (protocol §5). With
# theta2 = 0.03 the angle is a leaky integrator of sigma (a^e - a^f) with time constant
# 1 / (G theta2) ~ 0.2-0.4 s, so it follows the learned activation bumps instead of integrating
# them. Coxa 0.8: sweep +-29 deg (protocol §5: +-20-30), most retracted at ~0.84 of the cycle (late
# stance), ~8 cm/s; coxa 1.5 gave +-34 deg and ~12 cm/s (the sweep saturates near sigma/theta2).
# Femur 1.5: lift to -33 deg at ~0.1 of the cycle (a visible foot lift), touch-down near 0.5.
gain: {coxa: 1.0, femur: 1.5}        # coxa 0.8 in phantomx (see the head of this file)
sigma_e: {coxa: 2.0, femur: 3.0}     # coxa 1.5 in the paper and phantomx (see the head of this file)
sigma_f: {coxa: -2.0, femur: -3.0}   # sigma_f = -sigma_e (protocol §1)
theta1: 0.006666666666666667         # 1/150, paper's value (unchanged)
# Paper's 0.008 -> 0.03. With 0.008 the pull to rest (time constant ~2.5 s at G 0.5, longer than the
# 2.23 s cycle) made p a pure integral: femur amplitude 10-25 deg, femur held ~75 deg above rest by
# the broad flexor activation (eps = 4), early touch-down while the coxa still protracted (the
# robot pushed itself backward or dragged its feet). 0.03 holds the femur near the standing pose in
# stance and puts the coxa retraction inside the stance.
theta2: 0.03
kappa: {coxa: 0.0, femur: 0.6}       # peak threshold of the phase control: h(a - kappa) / (1 - kappa)
flip_tilt: 80.0          # degrees of torso tilt that count as a flipped (diverged) robot
