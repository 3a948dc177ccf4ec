# Payload (beyond the paper; README "Robustness scenarios"): 2 kg fixed on top of the 2 kg robot's torso.
name: payload-heavy
kind: payload
duration: 60.0
forced_legs: []
cut_legs: []
error_legs: [1, 2, 3, 4, 5, 6]
payload:
  mass: 2.0              # kg
  offset: [0.0, 0.0, 0.04]  # m in the torso frame
