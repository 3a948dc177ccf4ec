"""Time the bare hexapod physics and the per-step hexapod calls of the training loop.

    python -m benchmarks.bench_physics [simulated seconds]      (from the repository root)

Prints microseconds per network step (robot.substeps physics steps) of bare physics, and per call of
sensors() + command() + joint_angles(), measured in the same run (absolute times drift on shared machines).
"""

import sys
import time

from cpgctl.config import RobotConfig
from cpgctl.hexapod import Hexapod, bare_physics_seconds


def main(seconds: float = 100.0) -> None:
    robot = RobotConfig()
    steps = round(seconds / (robot.timestep * robot.substeps))
    physics_us = bare_physics_seconds(robot, seconds) / steps * 1e6
    hexapod = Hexapod(robot)
    p = hexapod.rest.copy()
    start = time.perf_counter()
    for _ in range(steps):
        hexapod.sensors()
        hexapod.command(p)
        hexapod.joint_angles()
    calls_us = (time.perf_counter() - start) / steps * 1e6
    print(f"bare physics: {physics_us:.1f} us per network step ({robot.substeps} x {robot.timestep * 1e3:g} ms), "
          f"{seconds / (physics_us * steps * 1e-6):.0f}x real time")
    print(f"sensors + command + joint_angles: {calls_us:.2f} us ({100 * calls_us / physics_us:.1f} % of the physics)")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 100.0)
