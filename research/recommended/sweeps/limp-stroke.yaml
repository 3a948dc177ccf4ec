# Issue 23, robustness: the coxa stroke between the paper robot's (sigma +-1.5: no fall on a limp leg, 6.1 cm/s)
# and recommended-tripod's (+-2.0: 8.4 cm/s, falls), gain 1.0 (it saturates), the rest as shipped; the three
# robustness scenarios recommended-tripod loses to the paper's controller (limp leg, rough terrain, payload) and
# the 150 s phase shift. Seeds 10-12 (the seeds that chose the stroke):
#   cpgctl sweep run research/recommended/sweeps/limp-stroke.yaml --out runs/limp-stroke
name: limp-stroke
run: recommended-tripod
scenarios: [leg-damage, rough-terrain, payload-heavy, phase-shift]
axes:
  modulation.sigma_e.coxa: [1.7, 1.8, 1.9]
  modulation.sigma_f.coxa: [-1.7, -1.8, -1.9]
zip: [[modulation.sigma_e.coxa, modulation.sigma_f.coxa]]
seeds: {start: 10, stop: 13}
