# The calibration of the phase control modulation (eq. 4-6) for the PhantomX-class hexapod
# (configs/robot/phantomx.yaml); until 0.2 it was part of that robot config.
name: phantomx
# Resting position of eq. 6 = the standing pose (protocol §5, 9). Coxa 0 = leg perpendicular-ish to the
# body line. Femur +20 (down): in stance the extensor is cut by touch (eq. 5), so the femur settles
# where theta2 * (p_rest - p) balances the flexor tail, about 20 deg above p_rest, i.e. at 0..-10 deg.
p_rest: {coxa: 0.0, femur: 20.0}     # degrees
# Joint-unit scale of eq. 6: p[t+1] = p[t] + G * nu[t] degrees per network step (protocol §5). With
# theta2 = 0.03 the angle is a leaky integrator of sigma (a^e - a^f) with time constant
# 1 / (G theta2) ~ 0.2-0.4 s, so it follows the learned activation bumps instead of integrating
# them. Coxa 0.8: sweep +-29 deg (protocol §5: +-20-30), most retracted at ~0.84 of the cycle (late
# stance), ~8 cm/s; coxa 1.5 gave +-34 deg and ~12 cm/s (the sweep saturates near sigma/theta2).
# Femur 1.5: lift to -33 deg at ~0.1 of the cycle (a visible foot lift), touch-down near 0.5.
gain: {coxa: 0.8, femur: 1.5}
sigma_e: {coxa: 1.5, femur: 3.0}     # paper's extensor gains (unchanged)
sigma_f: {coxa: -1.5, femur: -3.0}   # sigma_f = -sigma_e (protocol §1, unchanged)
theta1: 0.006666666666666667         # 1/150, paper's value (unchanged)
# Paper's 0.008 -> 0.03. With 0.008 the pull to rest (time constant ~2.5 s at G 0.5, longer than the
# 2.23 s cycle) made p a pure integral: femur amplitude 10-25 deg, femur held ~75 deg above rest by
# the broad flexor activation (eps = 4), early touch-down while the coxa still protracted (the
# robot pushed itself backward or dragged its feet). 0.03 holds the femur near the standing pose in
# stance and puts the coxa retraction inside the stance.
theta2: 0.03
