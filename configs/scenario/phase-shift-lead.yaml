# phase-shift with the front legs shifted the other way (leading by T/4), over 600 s (beyond the paper).
name: phase-shift-lead
kind: phase-shift
duration: 600.0          # seconds: re-synchronisation at the paper's coupling takes minutes (README)
t_shift: 44.6            # seconds
delta: 1.6725           # seconds, 3T/4: the front legs lead the others by T/4 (the reverse direction)
forced_legs: [1, 2]
cut_legs: []
error_legs: [3, 4, 5, 6]
recovery_threshold: 5.0  # degrees of pose error
