# The recommended tripod (issue 23; research/recommended/README.md): `cpgctl train --config recommended-tripod`.
# Options on the command line beat this file (--architecture self-sense, --gait tripod-2p8, --seed 7).
gait: tripod
architecture: proposed
robot: phantomx
modulation: recommended
network: recommended
training: paper
