# Issue 23, item 3: with the recommended network the caterpillar design's end pairs step twice per cycle on the
# held-out seeds (sweeps/check-gaits.yaml); the same design with the paper's network (issue 15's caterpillar) on
# the same seeds 13-17, for its stepping and its phase shift (lag T/4, 150 s). Run from the repository root:
#   cpgctl sweep run research/recommended/sweeps/check-caterpillar-paper.yaml --out runs/check-caterpillar-paper --workers 1
name: check-caterpillar-paper
run: recommended-caterpillar
network: paper
scenarios: [phase-shift]
axes:
  scenario.duration: [150]
seeds: {start: 13, stop: 18}
