# Issue 23, robustness: why does recommended-tripod fall on a limp leg (check-robustness: 4 of 5 held-out seeds
# tip over 10-14 s after leg 3 goes limp; the paper's proposed controller never falls)? Each of the recommended
# controller's three departures from the paper's proposed controller is undone in turn, the rest kept:
#   A  recommended-tripod as shipped
#   B  the paper robot's coxa stroke (gain 0.8, sigma +-1.5) instead of the longer one (1.0, +-2.0)
#   C  no femur peak threshold (kappa 0) instead of 0.6
#   D  the paper's network instead of the recommended one
#   E  all three undone: the paper's proposed controller on the phantomx robot (as check-robustness's baseline)
# Seeds 10-12 (10 and 11 chose the stroke; the limp leg chose nothing); 60 s leg damage as in `reproduce`,
# at --log full so that research/recommended/limp.py can read the torso, the contacts and the commands:
#   cpgctl sweep run research/recommended/sweeps/limp.yaml --out runs/limp --log full
name: limp
run: recommended-tripod
scenarios: [leg-damage]
axes:
  modulation.gain.coxa:    [1.0, 0.8, 1.0, 1.0, 0.8]
  modulation.sigma_e.coxa: [2.0, 1.5, 2.0, 2.0, 1.5]
  modulation.sigma_f.coxa: [-2.0, -1.5, -2.0, -2.0, -1.5]
  modulation.kappa.femur:  [0.6, 0.6, 0.0, 0.6, 0.0]
  network: [recommended, recommended, recommended, paper, paper]
zip: [[modulation.gain.coxa, modulation.sigma_e.coxa, modulation.sigma_f.coxa, modulation.kappa.femur, network]]
seeds: {start: 10, stop: 13}
