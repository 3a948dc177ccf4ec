# Slope (beyond the paper; README "Robustness scenarios"): the floor tilted 5 degrees, uphill along the
# walking direction (+x); made by tilting gravity (cpgctl/robot/world.py), the same physics as a tilted plane.
name: slope
kind: slope
duration: 60.0
forced_legs: []
cut_legs: []
error_legs: [1, 2, 3, 4, 5, 6]
slope:
  angle: 5.0             # degrees; > 0 uphill, < 0 downhill
