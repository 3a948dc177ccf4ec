# Leg damage (beyond the paper; README "Robustness scenarios"): from t_damage, leg 3's (hind left) tibia
# is shortened to half its length (a second model of the same layout, made with MjSpec).
name: leg-damage-short-tibia
kind: leg-damage
duration: 60.0
forced_legs: []
cut_legs: []
error_legs: [1, 2, 3, 4, 5, 6]
damage:
  leg: 3
  mode: short-tibia           # limp (servo gains 0), locked (servos hold the angles of t_damage), short-tibia
  t_damage: 20.0         # seconds
  tibia_scale: 0.5       # short-tibia: fraction of the tibia kept
