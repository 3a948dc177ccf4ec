# Issue 23, item 2: why does the lowered femur rest lose the proposed controller's re-synchronisation?
# The recommended network on the clean-stepping tripod robot, femur rest +20 / +10 / 0 deg, seed 10,
# the 150 s phase shift (lag T/4); run at --log full so that the sensors, the sensory and motor CPGs and
# the drive can be read from the logs (research/recommended/mechanism.py).
name: mechanism
gait: tripod
architecture: proposed
robot: phantomx-femur-peak
network: threshold-per-activation-motor-l1-0-l2-0.3-sensory-l2-0.3
training: paper
scenarios: [phase-shift]
axes:
  robot.p_rest.femur: [20.0, 10.0, 0.0]
  scenario.duration: [150]
seeds: [10]
