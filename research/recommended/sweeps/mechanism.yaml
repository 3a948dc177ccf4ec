# Issue 23, item 2: why does the lowered femur rest lose the proposed controller's re-synchronisation?
# The recommended network on the clean-stepping tripod robot, femur rest +20 / +10 / 0 deg, seed 10,
# the 150 s phase shift (lag T/4); run at --log full so that the sensors, the sensory and motor CPGs and
# the drive can be read from the logs (research/recommended/mechanism.py).
name: mechanism
gait: tripod
architecture: proposed
modulation: femur-peak
network: recommended
training: paper
scenarios: [phase-shift]
axes:
  modulation.p_rest.femur: [20.0, 10.0, 0.0]
  scenario.duration: [150]
seeds: [10]
