# sensory-cut over 400 s (beyond the paper's horizon): re-synchronisation at the paper's coupling takes minutes.
name: sensory-cut-long
kind: sensory-cut
duration: 400.0          # seconds
t_shift: 44.6
delta: 0.5575
forced_legs: [1, 2]
cut_legs: [6]
error_legs: [3, 4, 5, 6]
recovery_threshold: 5.0
