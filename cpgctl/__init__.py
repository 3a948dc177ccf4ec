"""cpgctl: neurodynamic sensory-motor phase binding (CPG-RBF phase controller) on a MuJoCo hexapod."""

__version__ = "0.1.0"
