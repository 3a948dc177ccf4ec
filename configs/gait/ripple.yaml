# Ripple gait (Fig. 3c, protocol §2): one leg swings at a time in the order 3, 2, 6, 4, 1, 5.
name: ripple
period: 2.23
swing_duration: 0.16666666666666666
swing_start: {3: 0.0, 2: 0.16666666666666666, 6: 0.3333333333333333, 4: 0.5, 1: 0.6666666666666666, 5: 0.8333333333333334}
