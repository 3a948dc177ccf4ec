# The frequency study of frequency.yaml (issue 14, README "Frequency adaptation (beyond the paper)") with
# `network: adaptive-drive` ((A4) weighted by the drive's power): 15 trainings of 400 s (float for float
# those of frequency.yaml), 120 rows of 300 s (the frozen ones are frequency.yaml's). Made with
#   cpgctl sweep run frequency-drive --out SWEEP
#   cpgctl plot SWEEP          # SWEEP/figures/fig12.csv, committed as results/frequency-adaptation-drive.csv
name: frequency-drive
gait: tripod
network: adaptive-drive
training: paper
scenarios: [period-change, period-change-faster10, period-change-slower20, period-change-faster20]
axes:
  architecture: [self-sense, circ-sense, proposed]
  scenario.omega: [frozen, free]
seeds: 5
