"""cpgctl: neurodynamic sensory-motor phase binding (CPG-RBF phase controller) on a MuJoCo hexapod."""

import os

# MuJoCo picks its OpenGL backend at import time; headless rendering needs one before that.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.2.0"
