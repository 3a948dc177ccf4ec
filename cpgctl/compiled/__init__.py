"""Whether this process runs the loop's compiled copies (``cpgctl.compiled.rows``): yes, unless numba cannot be
imported or ``CPGCTL_KERNEL=off`` is set (numpy everywhere, the switch that also turns the compiled controller
step off, to compare the paths). Imported on first use, so that numba's import is paid only by processes that
run a loop."""

from __future__ import annotations

import os


def off() -> bool:
    """``CPGCTL_KERNEL=off`` is set: numpy everywhere (``controller.compiled_kernel`` reads it too)."""
    return os.environ.get("CPGCTL_KERNEL", "on") == "off"


def copies():
    """The module ``cpgctl.compiled.rows``, or None (the callers then take their numpy code)."""
    if off():
        return None
    try:
        from cpgctl.compiled import rows as module
    except ImportError:
        return None
    return module
