# Caterpillar gait (Fig. 3b, protocol §2; pairs {3,4}, {1,2}, {5,6}) with the middle pair's coxa events swapped
# (beyond the paper, issue 15; research/gait-study/README.md §6): the middle coxa retracts in the air (d^e in the middle
# third of its swing) and protracts on the ground (d^f in the middle third of its stance), so that the middle
# feet are behind the centre of mass while the hind pair is up and in front of it while the front pair is up.
# With configs/modulation/coxa-stance-ends.yaml every leg steps once per cycle in order and the torso stays
# within 4 deg, but the middle legs brake the body: it walks backward at 0.65 cm/s (§7). Kept for the study;
# the caterpillar design is caterpillar-middle-early-retraction.
name: caterpillar-middle-brake
period: 2.23
swing_duration: 0.3333333333333333
swing_start: {3: 0.0, 4: 0.0, 1: 0.3333333333333333, 2: 0.3333333333333333, 5: 0.6666666666666666, 6: 0.6666666666666666}
events:
  - {joint: "coxa(5)", direction: e, start: 0.7777777777777778, end: 0.8888888888888888}
  - {joint: "coxa(6)", direction: e, start: 0.7777777777777778, end: 0.8888888888888888}
  - {joint: "coxa(5)", direction: f, start: 0.2222222222222222, end: 0.4444444444444444}
  - {joint: "coxa(6)", direction: f, start: 0.2222222222222222, end: 0.4444444444444444}
