# Issue 23, item 2, frequency: at T = 2.23 s the front legs' period changed by +10 % and -10 % (300 s) for
# recommended-tripod's proposed architecture on the held-out seeds 13-17: the period ratio followed, the phase
# recovered. Run into the check folder (its trainings are reused):
#   cpgctl sweep run research/recommended/sweeps/check-period.yaml --out runs/check --workers 1 --force
name: check-period
run: recommended-tripod
scenarios: [period-change, period-change-faster10]
seeds: {start: 13, stop: 18}
