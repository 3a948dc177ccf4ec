# The robustness study of issue 13 (README.md of this folder): the three architectures
# of the paper and the recommended network of issue 12 (configs/network/recommended.yaml, with
# the proposed architecture) as a 4th controller, x every robustness scenario shipped (60 s each: rough
# terrain at 4 amplitudes, slopes up / down / steep, a limp / locked / short-tibia leg 3, sensor flips and
# delay, payloads of 0.5 and 2 kg), x seeds 0-4: the seed of each training is also the seed of the random
# parts (terrain map, sensor flips), so every seed walks another field. 20 trainings of 400 s (the paper's)
# and 280 scenario rows. Made with
#   cpgctl sweep run research/robustness-study/sweep.yaml --out runs/robustness --workers 2
#   python research/robustness-study/robustness_table.py runs/robustness/results.csv
# which reduces its table to research/robustness-study/robustness-study.csv and draws Fig. 11
# (research/robustness-study/figures/fig11.png) from it.
name: robustness
gait: tripod
network: paper
training: paper
scenarios: [rough-terrain-low, rough-terrain, rough-terrain-high, rough-terrain-hard, slope, slope-down,
            slope-steep, leg-damage, leg-damage-locked, leg-damage-short-tibia, sensor-noise, sensor-delay,
            payload, payload-heavy]
axes:
  architecture: [self-sense, circ-sense, proposed, proposed]
  network: [paper, paper, paper, recommended]
zip: [[architecture, network]]
seeds: 5
