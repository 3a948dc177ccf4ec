# Beyond the paper (issue 12, research/synchronisation-search/README.md): the paper's network (paper.yaml) with
#  - the threshold of eq. (10) moved from the summed input onto each sensory RBF activation:
#    c_j = sum_i W[i, j] h(a^sens_{i,j} - 0.5) / (1 - 0.5), so a minority of shifted legs still drives
#    the motor CPGs (at lambda1 = 0.5 on the mean of eq. 2 it is cut off), each sensor with its peak only;
#  - the motor CPGs coupled linearly (lambda1 = 0) and 6x more strongly (lambda2 = 0.3);
#  - the sensory CPGs coupled 6x more strongly (lambda2 = 0.3, lambda1 stays 0.5), so a shifted sensor
#    is re-locked within seconds instead of 60-80 s.
# Measured (400 s tripod trainings; seeds 0-4 x shifts lag T/4, lag T/8, lead T/4): at 150 s self-sense
# fails and proposed ends lowest on 15/15, circ-sense recovers on 9/15 only, so all three claims 9/15
# (held-out seeds 5-6: 4/6); at 300 s all three 14/15 (held out 6/6). research/synchronisation-search/README.md.
matsuoka: {tau: 0.5, gamma: 0.25, alpha: 2.5, beta: 2.5, lambda1: 0.5, lambda2: 0.05}
sensory_coupling: {lambda2: 0.3}
motor_coupling: {lambda1: 0.0, lambda2: 0.3}
activation_threshold: 0.5
eps_sensory: 12.0
eps_motor: 4.0
dt: 0.01
init_state_scale: 0.1
init_weight_scale: 0.3
eta: {kind: constant, eta0: 1.0, tau: 100.0}
