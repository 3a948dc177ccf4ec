# Issue 23: the phase shift of protocol §7 with the front legs leading by T/4 (Delta = 3T/4; 150 s).
name: phase-shift-lead4
kind: phase-shift
duration: 150.0
t_shift: 44.6
delta: 1.6725            # seconds, 3T/4: the front legs lead the others by T/4
forced_legs: [1, 2]
cut_legs: []
error_legs: [3, 4, 5, 6]
recovery_threshold: 5.0
