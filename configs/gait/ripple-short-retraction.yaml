# Ripple gait (Fig. 3c, protocol §2) with a shorter coxa retraction event (beyond the paper, issue 15; README
# "Gaits that walk"; research/gait-study/README.md §5): d^e of the coxa spans 0.2 of the 5/6 stance (1/6 of the cycle, the
# tripod's length) around protocol §2's centre, instead of its third (5/18 of the cycle). The RBF centroid of the
# long window lies further inside the CPG's limit cycle, so its peak activation stayed below the paper's overlap
# bounds (sensory 0.89-0.90, extensor 0.994-0.995); at 0.2: 0.97 / 0.999. With the coxa stance reflex of
# configs/modulation/coxa-stance.yaml the stance retraction no longer depends on that event's length.
name: ripple-short-retraction
period: 2.23
swing_duration: 0.16666666666666666
swing_start: {3: 0.0, 2: 0.16666666666666666, 6: 0.3333333333333333, 4: 0.5, 1: 0.6666666666666666, 5: 0.8333333333333334}
retract_fraction: 0.2
