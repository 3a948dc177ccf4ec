# Frequency adaptation (issue 14, beyond the paper; README "Frequency adaptation (beyond the paper)"):
# do the other legs follow front legs whose rhythm changes, with and without adaptation? The 2.23 s tripod,
# the three architectures, adaptation off / on, seeds 0-2: 18 trainings of 400 s, each evaluated in the
# 10 % slower and 10 % faster period-change scenarios (36 rows). Made with
#   cpgctl sweep run frequency --out results/sweep/frequency
# and the table committed as results/frequency-adaptation.csv (the columns of the figure; results/README.md).
name: frequency
gait: tripod
network: paper
training: paper
scenarios: [period-change, period-change-faster10]
axes:
  network.adaptation.enabled: [false, true]
  architecture: [self-sense, circ-sense, proposed]
seeds: 3
