# sensory-cut over 600 s (beyond the paper's horizon): re-synchronisation at the paper's coupling takes minutes.
name: sensory-cut-long
kind: sensory-cut
duration: 600.0          # seconds: re-synchronisation at the paper's coupling takes minutes (README)
t_shift: 44.6
delta: 0.5575
forced_legs: [1, 2]
cut_legs: [6]
error_legs: [3, 4, 5, 6]
recovery_threshold: 5.0
