# Issue 23, item 2, frequency: recommended-tripod's proposed architecture trained at the other tripod periods
# (T = 1.6, 2.0, 2.8, 3.2 s) on the held-out seeds 13-17: the training's promises (the paper's overlap bounds,
# clean stepping, the tripod groups within 30 deg and >= 150 deg apart). A sweep needs a scenario: the cheapest
# shipped one (sensor-noise, 60 s) is run and reported as it comes. Run from the repository root:
#   cpgctl sweep run research/recommended/sweeps/check-frequency.yaml --out runs/check-frequency --workers 1
name: check-frequency
run: recommended-tripod
scenarios: [sensor-noise]
axes:
  gait: [tripod-1p6, tripod-2p0, tripod-2p8, tripod-3p2]
seeds: {start: 13, stop: 18}
