# Frequency adaptation (issue 14, beyond the paper; README.md of this folder):
# do the other legs follow front legs whose rhythm changes, with and without adaptation? The 2.23 s tripod
# trained with `network: adaptive` (at 2.23 s omega stays 1: the training is the paper's, float for float),
# the three architectures, seeds 0-4: 15 trainings of 400 s, each evaluated in the four period-change
# scenarios (10 % and 20 % slower and faster, 300 s) with omega frozen at its trained value (= adaptation
# off, bit for bit) and free (= on): 120 rows. Made with
#   cpgctl sweep run research/frequency/sweep.yaml --out runs/frequency
#   cpgctl plot runs/frequency     # Fig. 12 and its table, runs/frequency/figures/fig12.png, fig12.csv
# and the table committed as research/frequency/frequency-adaptation.csv (the columns of the figure; README.md of this folder).
name: frequency
gait: tripod
network: adaptive
training: paper
scenarios: [period-change, period-change-faster10, period-change-slower20, period-change-faster20]
axes:
  architecture: [self-sense, circ-sense, proposed]
  scenario.omega: [frozen, free]
seeds: 5
