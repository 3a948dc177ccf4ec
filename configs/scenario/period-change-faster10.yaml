# Period change (beyond the paper, README "Frequency adaptation"): from t_shift the front legs replay the
# reference time-scaled to a period 0.9 x T (10 % faster); pose error of the other legs against that scaled reference.
name: period-change-faster10
kind: period-change
duration: 300.0          # seconds (the phase needs long to settle: README "Frequency adaptation")
t_shift: 44.6            # seconds
delta: 0.0               # no phase shift (the phase drifts with the period)
period_factor: 0.9
forced_legs: [1, 2]
cut_legs: []
error_legs: [3, 4, 5, 6]
recovery_threshold: 5.0  # degrees of pose error
