# Caterpillar gait (Fig. 3b, protocol §2): one contralateral pair swings at a time: {3,4}, {1,2}, {5,6}.
name: caterpillar
period: 2.23
swing_duration: 0.3333333333333333
swing_start: {3: 0.0, 4: 0.0, 1: 0.3333333333333333, 2: 0.3333333333333333, 5: 0.6666666666666666, 6: 0.6666666666666666}
