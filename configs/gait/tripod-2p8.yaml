# Tripod gait (Fig. 3a) at another period (beyond the paper, README "Frequency adaptation"): groups {1,6,3} and {2,5,4} alternate.
name: tripod-2p8
period: 2.8           # T, seconds (beyond the paper: the fixed CPGs lock only near 2.23 s; train with network.adaptation)
swing_duration: 0.5   # w, fraction of the cycle
swing_start: {1: 0.0, 6: 0.0, 3: 0.0, 2: 0.5, 5: 0.5, 4: 0.5}
