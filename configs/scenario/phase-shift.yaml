# Phase shift (Sec. V-C, protocol §7): front legs replay the reference, shifted by delta from t_shift on.
name: phase-shift
kind: phase-shift
duration: 150.0          # seconds
t_shift: 44.6            # seconds
delta: 0.5575            # seconds, T/4 of the 2.23 s cycle
forced_legs: [1, 2]
cut_legs: []
error_legs: [3, 4, 5, 6]
recovery_threshold: 5.0  # degrees of pose error
