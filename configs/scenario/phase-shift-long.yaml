# phase-shift over 600 s (beyond the paper's horizon): re-synchronisation at the paper's coupling takes minutes.
name: phase-shift-long
kind: phase-shift
duration: 600.0          # seconds: re-synchronisation at the paper's coupling takes minutes (README)
t_shift: 44.6            # seconds
delta: 0.5575            # seconds, T/4 of the 2.23 s cycle
forced_legs: [1, 2]
cut_legs: []
error_legs: [3, 4, 5, 6]
recovery_threshold: 5.0  # degrees of pose error
