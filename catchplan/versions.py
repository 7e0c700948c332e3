"""Versions of catchplan and what it runs on, for every result record.

Read from the installed distributions' metadata, so nothing is imported to learn them.
"""

from __future__ import annotations

import platform
from functools import lru_cache
from importlib import metadata

PACKAGES = ("catchplan", "numpy", "scipy", "sympy", "matplotlib", "click", "pybullet", "mujoco")


@lru_cache(maxsize=1)
def versions() -> dict[str, str]:
    from . import _numerics

    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    out["numerics"] = _numerics.current()
    return out
