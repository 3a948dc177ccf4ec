"""The version of cpgctl and the folder of its source: what a log records of the code that wrote it (a module of
its own, so that the layers read it without importing the package's public API)."""

from pathlib import Path

__version__ = "0.2.0"

PACKAGE_DIR = Path(__file__).resolve().parent.parent
"""The folder of the cpgctl package (the sources a reference's fingerprint hashes)."""
