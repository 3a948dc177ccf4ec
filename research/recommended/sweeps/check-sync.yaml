# Issue 23, item 2: recommended-tripod on the held-out seeds 13-17 (chosen on 10, 11; no seed here chose
# anything), its three architectures, the phase shift lagging T/4 and T/8 and leading T/4, and the sensory cut
# (lag T/4), all 150 s. Run from the repository root (the scenario paths are relative to it):
#   cpgctl sweep run research/recommended/sweeps/check-sync.yaml --out runs/check --workers 1
name: check-sync
run: recommended-tripod
scenarios: [phase-shift, research/recommended/scenarios/phase-shift-lag8.yaml,
            research/recommended/scenarios/phase-shift-lead4.yaml, sensory-cut]
axes:
  architecture: [proposed, self-sense, circ-sense]
seeds: {start: 13, stop: 18}
