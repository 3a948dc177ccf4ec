# Self-sense (Sec. V-C, Fig. 7): coxa(k) takes back(k), femur(k) takes touch(k).
name: self-sense
routing: single
source: {1: 1, 2: 2, 3: 3, 4: 4, 5: 5, 6: 6}
coxa_sensor: back
femur_sensor: touch
