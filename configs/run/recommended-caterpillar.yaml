# The recommended caterpillar (issue 23; research/recommended/README.md): the caterpillar that walks (README,
# "Gaits that walk") with the recommended network. `cpgctl train --config recommended-caterpillar`; command-line
# options beat it.
gait: caterpillar-middle-early-retraction
architecture: proposed
robot: phantomx-coxa-stance-ends-middle-sweep
network: threshold-per-activation-motor-l1-0-l2-0.3-sensory-l2-0.3
training: paper
