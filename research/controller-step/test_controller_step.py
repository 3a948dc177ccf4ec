"""research/controller-step: the lockstep check steps its numpy twin at every loop step and catches one flipped
bit; step_parts times the calls the loop makes (each part called, the controller once per step)."""

import numpy as np
import pytest

from cpgctl.config import load_run
from cpgctl.neuro.controller import compiled_kernel

needs_kernel = pytest.mark.skipif(compiled_kernel() is None, reason="the compiled kernel is off on this machine")


@needs_kernel
def test_lockstep_twin_steps_with_the_loop_and_agrees(driver):
    check = driver("controller-step", "kernel_check")
    run = load_run(seed=0, duration=3.0)
    both, out = check.lockstep(run)
    assert out.status == "complete" and out.steps == 300
    assert both.steps == both.twin_steps == 300 and both.first is None
    assert both.twin.y is not both.kernel.y and not np.array_equal(both.twin.y, check.PhaseController.from_run(run).y)
    assert check.main(3.0, "ripple-short-retraction", "proposed", 0, "phantomx-coxa-stance", "recommended")


@needs_kernel
def test_lockstep_reports_the_first_step_where_one_bit_differs(driver, monkeypatch):
    check = driver("controller-step", "kernel_check")
    made = check.Lockstep.__init__

    def flipped(self, run):  # the twin's first motor CPG state one bit off: the very first step must differ
        made(self, run)
        self.twin.y[0, 18, 0] = np.nextafter(self.twin.y[0, 18, 0], np.inf)

    monkeypatch.setattr(check.Lockstep, "__init__", flipped)
    both, out = check.lockstep(load_run(seed=0, duration=2.5))
    assert both.first == (0, "rec") and both.twin_steps == out.steps == 250


def test_step_parts_times_every_call_the_loop_makes(driver):
    parts = driver("controller-step", "step_parts")
    m = parts.measure(2.5, "full")
    assert m["steps"] == 250 and m["calls"][parts.CONTROLLER] == 250  # the loop's step, once per network step
    assert set(m["calls"]) == {part for _, _, part in parts.PARTS} | {parts.CONTROLLER}
    assert all(s >= 0 for s in m["parts"].values()) and 0 < sum(m["parts"].values()) <= m["thread"]
    assert parts.main(["2.5", "summary"]) == 0
    from cpgctl.neuro.controller import PhaseController
    from cpgctl.robot.hexapod import HexapodBatch

    assert PhaseController.stepper.__qualname__ == "PhaseController.stepper"  # the timers are gone again
    assert HexapodBatch.read.__qualname__ == "HexapodBatch.read"
