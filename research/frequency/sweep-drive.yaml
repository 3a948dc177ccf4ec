# The frequency study of sweep.yaml (issue 14, README.md of this folder) with
# `network: adaptive-drive` ((A4) weighted by the drive's power): 15 trainings of 400 s (float for float
# those of sweep.yaml), 120 rows of 300 s (the frozen ones are sweep.yaml's). Made with
#   cpgctl sweep run research/frequency/sweep-drive.yaml --out runs/frequency-drive
#   cpgctl plot runs/frequency-drive   # runs/frequency-drive/figures/fig12.csv, committed as research/frequency/frequency-adaptation-drive.csv
name: frequency-drive
gait: tripod
network: adaptive-drive
training: paper
scenarios: [period-change, period-change-faster10, period-change-slower20, period-change-faster20]
axes:
  architecture: [self-sense, circ-sense, proposed]
  scenario.omega: [frozen, free]
seeds: 5
