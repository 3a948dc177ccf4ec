# Caterpillar gait (Fig. 3b, protocol §2; pairs {3,4}, {1,2}, {5,6}) with the middle pair's coxa retraction moved
# to right after its touch-down (beyond the paper, issue 15; research/gait-study/README.md §7): d^e of coxa(5), coxa(6) on
# [0, 0.15) instead of protocol §2's middle third of the stance [2/9, 4/9), so that the middle feet, set down far
# forward, push the body over them before the front pair lifts (at 1/3) and stand ahead of the centre of mass
# while it is up; the end pairs' retraction d^e 0.15 of the stance earlier (retract_shift); swings of 0.32 of the
# cycle (protocol §2: 1/3; over seeds 0-6 the fewest double steps). With
# configs/modulation/coxa-stance-ends-middle-sweep.yaml every leg steps once per cycle in order on seeds 0-9,
# 4.2-4.6 cm/s (50-53 % of the tripod design's).
name: caterpillar-middle-early-retraction
period: 2.23
swing_duration: 0.32
swing_start: {3: 0.0, 4: 0.0, 1: 0.3333333333333333, 2: 0.3333333333333333, 5: 0.6666666666666666, 6: 0.6666666666666666}
retract_shift: -0.15
events:
  - {joint: "coxa(5)", direction: e, start: 0.0, end: 0.15}
  - {joint: "coxa(6)", direction: e, start: 0.0, end: 0.15}
