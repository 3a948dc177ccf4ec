# Issue 23, robustness: which of recommended-tripod's departures from the paper's proposed controller costs it
# speed on rough terrain and under the payload (check-robustness: 0.49 and 0.93 of its speed against the paper's
# 0.98 and 1.01)? The five variants of limp.yaml (A shipped, B the paper's stroke, C no femur peak threshold,
# D the paper's network, E the paper's proposed controller), seeds 10-12, 60 s as in `reproduce`. Run into the
# limp folder to reuse its trainings:
#   cpgctl sweep run research/recommended/sweeps/departures.yaml --out runs/limp --force
name: departures
run: recommended-tripod
scenarios: [rough-terrain, payload-heavy]
axes:
  modulation.gain.coxa:    [1.0, 0.8, 1.0, 1.0, 0.8]
  modulation.sigma_e.coxa: [2.0, 1.5, 2.0, 2.0, 1.5]
  modulation.sigma_f.coxa: [-2.0, -1.5, -2.0, -2.0, -1.5]
  modulation.kappa.femur:  [0.6, 0.6, 0.0, 0.6, 0.0]
  network: [recommended, recommended, recommended, paper, paper]
zip: [[modulation.gain.coxa, modulation.sigma_e.coxa, modulation.sigma_f.coxa, modulation.kappa.femur, network]]
seeds: {start: 10, stop: 13}
