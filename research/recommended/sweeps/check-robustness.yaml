# Issue 23, item 2: the robustness scenarios that `cpgctl reproduce` runs (reproduce.ROBUSTNESS, 60 s each) for the
# proposed architecture of recommended-tripod beside the paper's proposed controller (phantomx, network paper),
# on the held-out seeds 13-17. Run into the check folder (its recommended trainings are reused):
#   cpgctl sweep run research/recommended/sweeps/check-robustness.yaml --out runs/check --workers 1 --force
name: check-robustness
run: recommended-tripod
scenarios: [rough-terrain, slope, leg-damage, sensor-noise, payload-heavy]
axes:
  modulation: [recommended, phantomx]
  network: [recommended, paper]
zip: [[modulation, network]]
seeds: {start: 13, stop: 18}
