"""Fixtures of the studies' smoke tests: ``driver`` loads a study's driver as a module, ``reduced_sweep`` shrinks a
study's sweep file to seconds of simulation (the same axes, one value each where the study has many)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest
import yaml

RESEARCH = Path(__file__).resolve().parent


def _driver(study: str, name: str):
    """research/<study>/<name>.py imported as a module (its command-line entry point is ``main``)."""
    path = RESEARCH / study / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"research_{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _reduced_sweep(study: str, out: Path, *, sweep: str = "sweep.yaml", keep: tuple[str, ...] = ("architecture",),
                  training: float = 4.0, scenarios: list[str] | None = None, **axes) -> tuple[Path, dict]:
    """The study's sweep file, written into ``out``, reduced: trainings of ``training`` s, seed 0, each axis cut to
    its first value except those in ``keep`` (and the axes zipped with them), ``scenarios`` in place of the
    study's (default: the study's), and ``axes`` added (``scenario__duration=[6]`` for ``scenario.duration``).
    Returns the reduced file and the study's own spec."""
    spec = yaml.safe_load((RESEARCH / study / sweep).read_text())
    zipped = {a for group in spec.get("zip", []) if set(group) & set(keep) for a in group}
    small = dict(spec, training={"duration": training}, seeds=[0])
    small["axes"] = {k: (v if k in keep or k in zipped else v[:1]) for k, v in spec.get("axes", {}).items()}
    small["axes"].update({k.replace("__", "."): v for k, v in axes.items()})
    if scenarios is not None:
        small["scenarios"] = scenarios
    path = out / f"{study}-smoke.yaml"
    path.write_text(yaml.safe_dump(small, sort_keys=False))
    return path, spec


@pytest.fixture(scope="session")
def driver():
    return _driver


@pytest.fixture(scope="session")
def reduced_sweep():
    return _reduced_sweep
