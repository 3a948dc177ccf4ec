# The recommended ripple (issue 23; research/recommended/README.md): the ripple that walks (README, "Gaits that
# walk") with the recommended network. `cpgctl train --config recommended-ripple`; command-line options beat it.
gait: ripple-short-retraction
architecture: proposed
robot: phantomx
modulation: coxa-stance
network: recommended
training: paper
