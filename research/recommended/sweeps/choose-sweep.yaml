# Issue 23, item 2, second step of the choice (seeds 10, 11): at femur rest +20 deg the coxa gain saturates the
# speed at 6.9 cm/s (sweeps/choose.yaml, results/choose.csv); the coxa's eq. (4) gains sigma_e = -sigma_f set
# the sweep's saturation (~ sigma / theta2): do larger ones give >= 8 cm/s with the re-synchronisation kept?
name: choose-sweep
run: recommended-tripod
scenarios: [phase-shift]
axes:
  modulation.p_rest.femur: [20.0]
  modulation.gain.coxa: [1.0]
  modulation.sigma_e.coxa: [2.0, 2.5, 3.0]
  modulation.sigma_f.coxa: [-2.0, -2.5, -3.0]
  scenario.duration: [150]
zip: [[modulation.sigma_e.coxa, modulation.sigma_f.coxa]]
seeds: [10, 11]
