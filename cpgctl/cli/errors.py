"""What every command of the CLI shares: one line and a non-zero exit for an expected mistake, never a
traceback; Ctrl-C or SIGTERM as an interruption (exit 130)."""

from __future__ import annotations

import functools
from typing import Callable

import typer

from cpgctl.engine.stop import interrupt_on_signals, redeliver_interrupt  # noqa: F401  (its home is engine.stop)


def one_line(message: str) -> str:
    """``message`` on one line: a character that is not printable (a newline or carriage return in a key or name
    a file gave) written as its escape, ``\\r``."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in message)


def fail(message: str, code: int = 2) -> None:
    typer.echo(f"error: {one_line(message)}", err=True)
    raise typer.Exit(code)


def one_line_errors(interrupted: str, extra: Callable[[], tuple[type[BaseException], ...]] = tuple):
    """A decorator for a command: the project's user errors (and those ``extra()`` names, imported
    when the command runs) become one line and exit 2; an interruption the line ``interrupted``, exit 130."""

    def decorate(func):
        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            from cpgctl.config import CpgctlError  # the base of ConfigError, LogError, RunExists, SweepError

            interrupt_on_signals()
            try:
                return func(*args, **kwargs)
            except (CpgctlError, *extra()) as err:
                fail(str(err))
            except KeyboardInterrupt:
                fail(interrupted, 130)

        return wrapper

    return decorate


PHYSICS_HELP = ("Physics: mujoco (MuJoCo C, default) or warp (MuJoCo Warp: a GPU when present, else Warp's CPU "
                "device; needs the warp extra).")


def check_physics(physics: str) -> str:
    """The ``--physics`` value, checked before any work starts (an unknown kind, a missing extra: one line)."""
    from cpgctl.robot.physics import PhysicsError, label

    try:
        label(physics)
    except PhysicsError as err:
        fail(str(err))
    return physics
