# Circ-sense (Sec. V-C, Fig. 7, protocol §3): coxa(k) takes back(s(k)), femur(k) takes touch(s(k)),
# s(k) the neighbouring leg around the body ring FL, FR, MR, HR, HL, ML taken backwards.
name: circ-sense
routing: single
source: {1: 5, 2: 1, 3: 4, 4: 6, 5: 3, 6: 2}
coxa_sensor: back
femur_sensor: touch
