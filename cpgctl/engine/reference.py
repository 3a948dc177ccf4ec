"""The reference cache of a run folder: ``DIR/reference.h5``, the undisturbed run every scenario
compares with, made once and reused while its fingerprint matches (``cpgctl.engine.evaluate`` makes it).

The fingerprint hashes what determines the run: the run config, the start state, the model XML,
the versions of cpgctl, MuJoCo and numpy, and the code (the syntax tree of every module of the
package without docstrings, so that a docstring or comment edit keeps every reference and code
moved into a new module cannot escape it).
"""

from __future__ import annotations

import ast
import functools
import hashlib
from dataclasses import fields
from pathlib import Path

import mujoco
import numpy as np

from cpgctl.config import RunConfig
from cpgctl.neuro.controller import ControllerState
from cpgctl.robot.physics import label as physics_label
from cpgctl.store.log import LogError, load_arrays, open_log, read_status
from cpgctl.store.version import PACKAGE_DIR, __version__

REFERENCE_LOG = "reference.h5"


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    """The tree without its docstrings (and other bare string statements): they do not run."""
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list):
            kept = [n for n in body if not (isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant)
                                            and isinstance(n.value.value, str))]
            node.body = kept or [ast.Pass()]
    return tree


@functools.lru_cache(maxsize=1)
def code_hash() -> str:
    """sha256 of the syntax tree of every module of the package, docstrings and comments left out:
    any change to what runs (in any module, new ones included) changes it, a docstring edit does not."""
    root = PACKAGE_DIR
    h = hashlib.sha256()
    for src in sorted(root.rglob("*.py")):
        h.update(src.relative_to(root).as_posix().encode())
        h.update(ast.dump(_strip_docstrings(ast.parse(src.read_bytes()))).encode())
    return h.hexdigest()


def fingerprint(run: RunConfig, state: ControllerState, mjcf: str, physics: str = "mujoco") -> str:
    """Hash of everything the reference run depends on: config, start state, model XML, versions, code, and the
    physics when it is not MuJoCo C (``physics.label``: a MuJoCo Warp reference is not MuJoCo C's)."""
    h = hashlib.sha256()
    h.update(run.to_json().encode())
    for f in fields(state):
        a = np.ascontiguousarray(getattr(state, f.name), dtype=np.float64)
        h.update(f.name.encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    h.update(mjcf.encode())
    for version in (__version__, mujoco.__version__, np.__version__):
        h.update(version.encode())
    h.update(code_hash().encode())
    if physics != "mujoco":
        h.update(physics_label(physics).encode())
    return h.hexdigest()


def reference_ok(path: Path, n_steps: int, fp: str) -> bool:
    """A complete reference of at least ``n_steps`` steps made from the same start (``fp``)."""
    if read_status(path) != "complete":
        return False
    try:
        with open_log(path, kind="reference") as f:
            return (
                str(f.attrs.get("fingerprint", "")) == fp
                and "control/p" in f
                and f["control/p"].shape[0] >= n_steps
            )
    except LogError:
        return False


def load_reference(path: Path, n_steps: int) -> np.ndarray:
    """p^ref (n_steps, 12), float64, the commanded angles of a reference log."""
    arrays, _ = load_arrays(path, ["control/p"], kind="reference")
    return arrays["control/p"][:n_steps].astype(np.float64)
