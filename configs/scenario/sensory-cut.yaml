# Sensory cut (Sec. V-C, protocol §7): the phase shift, and leg 6's sensors read 0 from t_shift on.
name: sensory-cut
kind: sensory-cut
duration: 150.0
t_shift: 44.6
delta: 0.5575
forced_legs: [1, 2]
cut_legs: [6]
error_legs: [3, 4, 5, 6]
recovery_threshold: 5.0
