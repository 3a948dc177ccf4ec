# Issue 23, item 3: recommended-ripple and recommended-caterpillar (the walking designs of issue 15 with the
# recommended network) on the held-out seeds 13-17 (the designs were chosen on seeds 0-6), the proposed
# architecture, the phase shift lagging T/4 (150 s). Run from the repository root:
#   cpgctl sweep run research/recommended/sweeps/check-gaits.yaml --out runs/check-gaits --workers 1
name: check-gaits
run: recommended-ripple
scenarios: [phase-shift]
axes:
  gait: [ripple-short-retraction, caterpillar-middle-early-retraction]
  modulation: [coxa-stance, coxa-stance-ends-middle-sweep]
  scenario.duration: [150]
zip: [[gait, modulation]]
seeds: {start: 13, stop: 18}
