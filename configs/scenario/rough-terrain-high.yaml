# Rough terrain, felt (beyond the paper; README "Robustness scenarios"): a height field of seeded random bumps,
# RMS height 10 mm, correlation length 8 cm (about a foot's step), flat within 0.4 m of the start.
name: rough-terrain-high
kind: rough-terrain
duration: 60.0           # seconds: the field is 12 m wide, the robot walks ~8 cm/s
forced_legs: []
cut_legs: []
error_legs: [1, 2, 3, 4, 5, 6]
terrain:
  amplitude: 0.01      # metres, RMS height of the bumps
  correlation_length: 0.08
  size: 6.0              # metres, half-width of the field
  flat_radius: 0.4
  seed: null             # the random parts: null = the trained run's seed (another map per seed)
