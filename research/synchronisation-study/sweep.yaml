# The synchronisation study of issue 12 (item 3; README.md of this folder):
# does the paper's Fig. 8 claim hold, and for which motor-layer coupling and which shift?
# Motor-layer lambda1 x lambda2 of eq. 10 (the sensory layer keeps the paper's 0.5 / 0.05) x the shift
# (lag T/4, lag T/8, lead T/4 of the 2.23 s cycle) x the three architectures x seeds 0-4:
# 135 trainings of 400 s (the paper's), each evaluated in both 150 s scenarios of protocol §7 at each
# shift (810 scenario rows). Made with
#   cpgctl sweep run research/synchronisation-study/sweep.yaml --out runs/synchronisation
#   cpgctl sweep report runs/synchronisation --by network.motor_coupling.lambda1 \
#       --by network.motor_coupling.lambda2 --by scenario.delta
# and the table committed as research/synchronisation-study/synchronisation-study.csv (README.md of this folder).
name: synchronisation
gait: tripod
network: paper
training: paper
scenarios: [phase-shift, sensory-cut]
axes:
  network.motor_coupling.lambda1: [0.0, 0.25, 0.5]
  network.motor_coupling.lambda2: [0.05, 0.1, 0.2]
  architecture: [self-sense, circ-sense, proposed]
  scenario.delta: [0.5575, 0.27875, 1.6725]
  scenario.duration: [150]
seeds: 5
