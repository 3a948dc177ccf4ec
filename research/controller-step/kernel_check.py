"""The compiled controller step against the numpy path in lockstep over a real closed-loop training.

    python scripts/kernel_check.py [DURATION] [GAIT] [ARCHITECTURE] [SEED] [ROBOT]

Runs one training (default the paper's: 400 s, tripod, proposed, seed 0) through the loop with two
controllers side by side, the kernel's driving the robot and the numpy path's fed the same sensors and
targets; after every activation and every update it compares, in float64 with ``np.array_equal``, the
whole record row (x, c, y, the 240 activations, a, nu, p) and every state (y, m, p). Prints the first
step where they differ, or that all steps agreed.
"""

import math
import sys

import numpy as np

from cpgctl.config import load_run
from cpgctl.neuro.controller import PhaseController
from cpgctl.robot.hexapod import HexapodBatch
from cpgctl.engine.loop import Member, run_loop
from cpgctl.neuro.targets import Drive, gait_events


class Lockstep:
    """The kernel's controller, with a numpy twin that checks every step."""

    def __init__(self, run):
        self.k, self.n = PhaseController.from_run(run), PhaseController.from_run(run, kernel=False)
        assert self.k.compiled and not self.n.compiled
        self.t, self.first = 0, None

    def __getattr__(self, name):
        return getattr(self.k, name)

    def _check(self, what, names):
        for name in names:
            if self.first is None and not np.array_equal(getattr(self.k, name), getattr(self.n, name)):
                self.first = (self.t, what, name)

    def activate(self, x):
        rec = self.k.activate(x)
        self.n.activate(x)
        self._check("activate", ("rec",))
        return rec

    def advance(self, d_e, d_f, eta):
        self.k.advance(d_e, d_f, eta)
        self.n.advance(d_e, d_f, eta)
        self._check("advance", ("y", "m", "p"))
        self.t += 1


def main(duration=400.0, gait="tripod", architecture="proposed", seed=0, robot="phantomx"):
    run = load_run(gait=gait, architecture=architecture, robot=robot, seed=int(seed), duration=float(duration))
    n = round(run.training.duration / run.network.dt)
    eta = run.network.eta
    drive = Drive([gait_events(run.gait)], dt=[run.network.dt], offset=[0], eta0=[eta.eta0],
                  tau=[math.inf if eta.kind == "constant" else eta.tau], n_steps=n)
    twin = Lockstep(run)
    (out,) = run_loop(physics=HexapodBatch(run.robot, 1), controller=twin, drive=drive,
                      members=[Member(None, {}, n)])
    where = "every step agreed" if twin.first is None else "first difference at step {} after {} in {}".format(*twin.first)
    print(f"{gait} {architecture} {robot} seed {seed}, {out.steps} steps ({out.status}): {where}")
    return twin.first is None


if __name__ == "__main__":
    sys.exit(0 if main(*sys.argv[1:]) else 1)
