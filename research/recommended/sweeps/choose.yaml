# Issue 23, item 2: choose recommended-tripod on seeds 10, 11 (the seeds of SPEC §11). The mechanism
# (README.md here): the femur rest at +20 deg keeps the sensors of every leg tied to that leg's own command
# after the phase shift, but walks at 6 cm/s; does a larger coxa gain (the stride) bring the speed to >= 8 cm/s
# without losing that? Phase shift lag T/4 at 150 s, proposed architecture.
name: choose
run: recommended-tripod
scenarios: [phase-shift]
axes:
  modulation.p_rest.femur: [20.0, 15.0]
  modulation.gain.coxa: [0.8, 1.0, 1.2, 1.5]
  scenario.duration: [150]
seeds: [10, 11]
