name: v01
robot: phantomx-femur-peak
training: {duration: 5.0}
scenarios: [phase-shift]
axes: {robot.theta2: [0.03], scenario.duration: [5.0], scenario.t_shift: [2.0]}
seeds: [0]
