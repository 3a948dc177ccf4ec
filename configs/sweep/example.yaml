# A small study (README, "Parameter sweeps"): does the threshold lambda1 of eq. 10 decide which
# architecture re-synchronises (protocol §10)? 2 values of lambda1 x 3 architectures x 2 seeds: 12 trainings
# of 400 s (the paper's), each evaluated in both 150 s scenarios of protocol §7 (24 rows in the table).
#   cpgctl sweep run example            # -> results/sweep/example/results.parquet
#   cpgctl sweep report results/sweep/example
name: example
gait: tripod                       # the base run: any part by shipped name, path or inline mapping
network: paper
training: paper
scenarios: [phase-shift, sensory-cut]
axes:                              # a config field by its dotted path, or a whole part by name
  network.matsuoka.lambda1: [0.0, 0.5]
  architecture: [self-sense, circ-sense, proposed]
seeds: 2                           # seeds 0 and 1 (also a list, or {start: 0, stop: 2})
