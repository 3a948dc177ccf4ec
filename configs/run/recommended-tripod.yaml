# The recommended tripod (issue 23; research/recommended/README.md): `cpgctl train --config recommended-tripod`.
# Options on the command line beat this file (--architecture self-sense, --gait tripod-2p8, --seed 7).
gait: tripod
architecture: proposed
robot: phantomx-recommended
network: threshold-per-activation-motor-l1-0-l2-0.3-sensory-l2-0.3
training: paper
