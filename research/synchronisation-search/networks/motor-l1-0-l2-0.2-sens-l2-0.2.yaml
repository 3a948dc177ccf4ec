matsuoka: {tau: 0.5, gamma: 0.25, alpha: 2.5, beta: 2.5, lambda1: 0.5, lambda2: 0.05}
eps_sensory: 12.0
eps_motor: 4.0
dt: 0.01                 # explicit Euler step, seconds
init_state_scale: 0.1    # CPG states start at uniform(-s, s) around the origin (seeded)
init_weight_scale: 0.3   # RBF weights start at uniform(-s, s) (seeded)
eta: {kind: constant, eta0: 1.0, tau: 100.0}   # eta = 1 (Sec. V-B)
motor_coupling: {lambda1: 0.0, lambda2: 0.2}
sensory_coupling: {lambda2: 0.2}
