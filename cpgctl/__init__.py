"""cpgctl: neurodynamic sensory-motor phase binding (CPG-RBF phase controller) on a MuJoCo hexapod.

The public API (``cpgctl.train``, ``cpgctl.evaluate``, ``cpgctl.open_run`` ...: ``cpgctl.api``, docs/api.md) is
loaded on first use, so that ``import cpgctl`` loads neither MuJoCo nor numba nor the labelled arrays.
"""

import os

# MuJoCo picks its OpenGL backend at import time; headless rendering needs one before that.
os.environ.setdefault("MUJOCO_GL", "egl")

from cpgctl.store.version import __version__  # noqa: E402  (after MUJOCO_GL)

_API = ("CpgctlError", "SCENARIO_KINDS", "EXPORT_FORMATS", "load_config", "train", "evaluate", "sweep", "open_run",
        "open_sweep", "export", "Run", "SweepFolder", "TrainResult", "ScenarioResult",
        # for the research drivers: batches, the paper's bounds and claims, metrics, Fig. 11's table
        "RunConfig", "train_many", "PAPER_OVERLAP", "FINAL_WINDOW", "roll_pitch_deg", "cpg_periods", "pose_error",
        "mean_last", "recovery_time", "synchronisation_claims", "lowest_error", "training_ok", "robustness_table",
        "robustness_stats", "robustness_controllers", "figure_11")
__all__ = ["__version__", *_API]


def __getattr__(name: str):
    """A public name of ``cpgctl.api``, imported when first asked for (PEP 562)."""
    if name in _API:
        from cpgctl import api

        return getattr(api, name)
    raise AttributeError(f"module 'cpgctl' has no attribute '{name}'")


def __dir__() -> list[str]:
    return sorted({*globals(), *_API})
