"""The compiled controller step against the numpy path in lockstep over a real closed-loop training.

    python research/controller-step/kernel_check.py [DURATION] [GAIT] [ARCHITECTURE] [SEED] [ROBOT] [NETWORK]

Runs one training (default the paper's: 400 s, tripod, proposed, seed 0, phantomx, paper) through the loop
(``cpgctl.engine.loop.run_loop``) with two controllers side by side: the kernel's drives the robot through
``PhaseController.stepper``, the call the loop makes at every network step, and its numpy twin
(``kernel=False``) is stepped with ``PhaseController.step`` on the same sensors, targets and rates right
after it. After every step it compares, in float64 with ``np.array_equal``, the whole record row (x, c, y,
the 240 activations, a, nu, p) and every state (y, m, p), and counts the twin's steps. Prints how many
steps each path took and the first step where they differ, or that every step agreed; exits 1 on a
difference or when the twin did not take every step.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from cpgctl.config import load_run
from cpgctl.engine.loop import Member, run_loop
from cpgctl.neuro.controller import PhaseController
from cpgctl.neuro.targets import Drive, gait_events
from cpgctl.robot.hexapod import HexapodBatch

COMPARED = ("rec", "y", "m", "p")


class Lockstep:
    """The kernel's controller, with a numpy twin stepped and compared after each of its steps."""

    def __init__(self, run):
        self.kernel, self.twin = PhaseController.from_run(run), PhaseController.from_run(run, kernel=False)
        if not self.kernel.compiled or self.twin.compiled:
            raise SystemExit("the compiled kernel is off here (CPGCTL_KERNEL=off, numba missing, or its "
                             "self-check failed on this CPU): nothing to compare")
        self.steps, self.twin_steps, self.first = 0, 0, None

    def __getattr__(self, name):  # everything the loop reads besides stepper is the kernel controller's
        return getattr(self.kernel, name)

    def stepper(self, x, d_e, d_f, eta):
        """The loop's step: the kernel's own stepper, then the twin's numpy step on the same arrays, compared."""
        step, twin = self.kernel.stepper(x, d_e, d_f, eta), self.twin

        def both() -> None:
            step()
            twin.step(x, d_e, d_f, eta)
            self.twin_steps += 1
            if self.first is None:
                for name in COMPARED:
                    if not np.array_equal(getattr(self.kernel, name), getattr(twin, name)):
                        self.first = (self.steps, name)
                        break
            self.steps += 1

        return both


def lockstep(run) -> tuple[Lockstep, object]:
    """Train ``run`` once through the loop with a Lockstep controller; (the Lockstep, the loop's outcome)."""
    n = round(run.training.duration / run.network.dt)
    eta = run.network.eta
    drive = Drive([gait_events(run.gait)], dt=[run.network.dt], offset=[0], eta0=[eta.eta0],
                  tau=[math.inf if eta.kind == "constant" else eta.tau], n_steps=n)
    both = Lockstep(run)
    (out,) = run_loop(physics=HexapodBatch(run.robot, 1, p_rest=run.modulation.p_rest), controller=both, drive=drive,
                      members=[Member(None, {}, n)])
    return both, out


def main(duration=400.0, gait="tripod", architecture="proposed", seed=0, robot="phantomx", network="paper") -> bool:
    run = load_run(gait=gait, architecture=architecture, robot=robot, network=network, seed=int(seed),
                   duration=float(duration))
    both, out = lockstep(run)
    ok = both.first is None and both.twin_steps == both.steps == out.steps
    where = ("every step agreed" if both.first is None else
             "first difference at step {} in {}".format(*both.first))
    print(f"{gait} {architecture} {robot} {network} seed {seed}: {out.steps} loop steps ({out.status}), kernel "
          f"{both.steps}, numpy twin {both.twin_steps}: {where}")
    return ok


if __name__ == "__main__":
    sys.exit(0 if main(*sys.argv[1:]) else 1)
