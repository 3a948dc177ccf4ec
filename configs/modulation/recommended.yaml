# The recommended tripod's modulation (issue 23, research/recommended/README.md): femur-peak.yaml (femur peak
# threshold kappa 0.6: every leg steps once per cycle) with the femur rest back at phantomx's +20 deg, and the
# stride from the coxa instead: coxa gain 0.8 -> 1.0 and coxa sigma_e = -sigma_f 1.5 -> 2.0 (eq. 4).
# Why: at rest 0 the stance foot's contact is marginal (raw contact chatters, 1.56 touch-downs per cycle), so after
# the phase shift touch and desc report the body's rocking instead of each leg's phase and the proposed controller
# locks 45 % of the way (13-17 deg); at +20 the contact stays firm and it re-synchronises (0.2-0.8 deg), but walks
# at 6.1-6.9 cm/s whatever the coxa gain; the larger coxa sigma gives 8.4 cm/s (chosen on seeds 10, 11).
# Made as the robot config phantomx-recommended before 0.2 split the modulation from the robot.
name: recommended
p_rest: {coxa: 0.0, femur: 20.0}     # degrees (femur-peak: 0; see the head of this file)
gain: {coxa: 1.0, femur: 1.5}        # coxa 0.8 in phantomx (see the head of this file)
sigma_e: {coxa: 2.0, femur: 3.0}     # coxa 1.5 in the paper and phantomx (see the head of this file)
sigma_f: {coxa: -2.0, femur: -3.0}   # sigma_f = -sigma_e (protocol §1)
theta1: 0.006666666666666667         # 1/150, paper's value (unchanged)
theta2: 0.03                         # as phantomx (the paper's 0.008 made p a pure integral)
kappa: {coxa: 0.0, femur: 0.6}       # peak threshold of the phase control: h(a - kappa) / (1 - kappa)
