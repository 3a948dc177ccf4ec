# Training of Sec. V-B: 400 s (40 000 Euler steps), learning on the whole run.
duration: 400.0
seed: 0
log_every: 10            # weights logged every this many network steps
