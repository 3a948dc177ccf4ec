# coxa-stance.yaml with the coxa stance reflex on the front and hind legs only (beyond the paper, issue 15;
# research/gait-study/README.md §6): for the caterpillar-middle-brake gait, whose middle legs protract on the ground. The
# earlier closest caterpillar (it walks backward at 0.65 cm/s, §7). Everything else is coxa-stance.yaml.
# Until 0.2 the study's robot config phantomx-coxa-stance-ends (robot and modulation together).
name: coxa-stance-ends
# Resting position of eq. 6 = the standing pose (protocol §5, 9). Coxa 0 = leg perpendicular-ish to the
# body line. Femur +20 (down): in stance the extensor is cut by touch (eq. 5), so the femur settles
# where theta2 * (p_rest - p) balances the flexor tail, about 20 deg above p_rest, i.e. at 0..-10 deg.
p_rest: {coxa: 0.0, femur: 0.0}      # degrees (phantomx: femur 20; see the head of this file)
# Joint-unit scale of eq. 6: p[t+1] = p[t] + G * nu[t] degrees per network step (protocol §5). With
# theta2 = 0.03 the angle is a leaky integrator of sigma (a^e - a^f) with time constant
# 1 / (G theta2) ~ 0.2-0.4 s, so it follows the learned activation bumps instead of integrating
# them. Coxa 0.8: sweep +-29 deg (protocol §5: +-20-30), most retracted at ~0.84 of the cycle (late
# stance), ~8 cm/s; coxa 1.5 gave +-34 deg and ~12 cm/s (the sweep saturates near sigma/theta2).
# Femur 1.5: lift to -33 deg at ~0.1 of the cycle (a visible foot lift), touch-down near 0.5.
gain: {coxa: 1.5, femur: 1.5}     # phantomx: coxa 0.8 (see the head of this file)
sigma_e: {coxa: 1.5, femur: 3.0}     # paper's extensor gains (unchanged)
sigma_f: {coxa: -1.5, femur: -3.0}   # sigma_f = -sigma_e (protocol §1, unchanged)
theta1: 0.006666666666666667         # 1/150, paper's value (unchanged)
# Paper's 0.008 -> 0.03. With 0.008 the pull to rest (time constant ~2.5 s at G 0.5, longer than the
# 2.23 s cycle) made p a pure integral: femur amplitude 10-25 deg, femur held ~75 deg above rest by
# the broad flexor activation (eps = 4), early touch-down while the coxa still protracted (the
# robot pushed itself backward or dragged its feet). 0.03 holds the femur near the standing pose in
# stance and puts the coxa retraction inside the stance.
theta2: 0.03
kappa: {coxa: 0.0, femur: 0.8}       # peak threshold of the phase control: h(a - kappa) / (1 - kappa)
search: 0.3                          # rho of eq. (5): h(max(a^e, rho) - x_touch)
stance_retract: {1: 0.5, 2: 0.5, 3: 0.5, 4: 0.5}   # rho_c of the front and hind legs; the middle legs: 0 (eq. 4)
protract_cut: {1: 1.0, 2: 1.0, 3: 1.0, 4: 1.0}     # c of the front and hind legs; the middle legs: 0 (eq. 4)
