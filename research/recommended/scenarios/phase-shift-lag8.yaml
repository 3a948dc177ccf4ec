# Issue 23: the phase shift of protocol §7 with the front legs lagging by T/8 (150 s).
name: phase-shift-lag8
kind: phase-shift
duration: 150.0
t_shift: 44.6
delta: 0.27875           # seconds, T/8 of the 2.23 s cycle
forced_legs: [1, 2]
cut_legs: []
error_legs: [3, 4, 5, 6]
recovery_threshold: 5.0
