# The recommended ripple (issue 23; research/recommended/README.md): the ripple that walks (README, "Gaits that
# walk") with the recommended network. `cpgctl train --config recommended-ripple`; command-line options beat it.
gait: ripple-short-retraction
architecture: proposed
robot: phantomx-coxa-stance
network: threshold-per-activation-motor-l1-0-l2-0.3-sensory-l2-0.3
training: paper
