# Sensor noise (beyond the paper; README "Robustness scenarios"): from t_start each of the 18 binary
# sensors reads its value of 10 network steps (0.1 s) earlier.
name: sensor-delay
kind: sensor-noise
duration: 60.0
forced_legs: []
cut_legs: []
error_legs: [1, 2, 3, 4, 5, 6]
noise:
  t_start: 20.0          # seconds
  flip_probability: 0.0  # per sensor and network step
  delay_steps: 10       # network steps of delay (0.01 s each)
  legs: [1, 2, 3, 4, 5, 6]
  seed: null             # the random parts: null = the trained run's seed (another map per seed)
