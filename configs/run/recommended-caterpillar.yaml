# The recommended caterpillar (issue 23; research/recommended/README.md): the caterpillar that walks (README, "Gaits
# that walk"). `cpgctl train --config recommended-caterpillar`; command-line options beat it.
# With the paper's network, not the recommended one: on the held-out seeds 13-14 the recommended network made the
# end pairs step twice per cycle (extensor overlap 0.9928 < 0.995, the order lost); with the paper's network it
# steps cleanly in order (53-54 % of recommended-tripod's speed) but does not re-synchronise after the phase
# shift (23 deg). research/recommended/README.md, section 5.
gait: caterpillar-middle-early-retraction
architecture: proposed
robot: phantomx
modulation: coxa-stance-ends-middle-sweep
network: paper
training: paper
