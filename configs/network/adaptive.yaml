# The paper's network (Sec. V-A) with frequency adaptation (beyond the paper; README "Frequency adaptation",
# cpgctl/neuro/adaptation.py eq. A1-A4): one omega per run shared by its 30 CPGs, dy/dt = omega f(y, c).
matsuoka: {tau: 0.5, gamma: 0.25, alpha: 2.5, beta: 2.5, lambda1: 0.5, lambda2: 0.05}
eps_sensory: 12.0
eps_motor: 4.0
dt: 0.01                 # explicit Euler step, seconds
init_state_scale: 0.1
init_weight_scale: 0.3
eta: {kind: constant, eta0: 1.0, tau: 100.0}
adaptation:
  enabled: true
  omega0: null           # start at tuned_period / T: the paper's ratio of free to gait period at every T
  tuned_period: 2.23     # s, the gait period the CPG parameters are tuned for (omega0 = 1 there)
  omega_min: 0.5         # omega is clipped to [omega_min, omega_max] (the log counts the clipped steps)
  omega_max: 2.0
  detector_gain: 0.1     # 1/s, while the weights learn: the drive is the target pulses d^e_j
  dead_band: 0.004       # Hz: CPGs entrained to the targets show no error, omega stays at its start
  follow_gain: 0.3       # 1/s, weights frozen (evaluation): the drive is the inputs of `layers`
  follow_dead_band: 0.0  # Hz
  detector_tau: 4.0      # s, the detector's low-pass (A3, A4)
  warmup: 20.0           # s after a start in which the filters settle and omega stays
  layers: sensory        # the CPGs whose inputs drive omega when the weights are frozen
  hebbian_gain: 0.0      # eps_H of the Hebbian term (A2); off: in closed loop it swung omega (README)
