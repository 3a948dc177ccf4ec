# Issue 23, item 2, the mechanism's own remedy (seeds 10, 11): at femur rest 0 a stance foot that the shifted
# front legs unload leaves the ground (contact chatter, README.md here), so touch and desc report the body's
# rocking, not the leg's phase. The femur search level rho of eq. (5) (modulation.search, README "Gaits that walk")
# pushes an airborne foot down outside its lift: does it keep the contact, and with it the re-synchronisation,
# at the speed of rest 0?
name: choose-search
run: recommended-tripod
scenarios: [phase-shift]
axes:
  modulation.search: [0.15, 0.3, 0.5]
  scenario.duration: [150]
seeds: [10, 11]
