"""Numerics that do not depend on the CPU: the same seed, the same record on any x86-64.

A simulated catch amplifies last-bit differences (docs/design.md, "Determinism"), and two
libraries under numpy choose their code by the CPU they run on: OpenBLAS its kernels
(``dot``, ``@``, ``lstsq`` sum in another order on an AVX-512 core than on an AVX2 one),
numpy its SIMD loops (``exp``, ``sin`` and reductions above the x86-64-v2 baseline). Measured:
the committed records of a machine with AVX-512 did not replay on an AMD EPYC without it
(7 of 14 replay tests), and ``OPENBLAS_CORETYPE`` alone moved a record.

:func:`pin` fixes both before numpy is loaded -- OpenBLAS to one kernel every x86-64 CPU
runs, numpy to its baseline loops -- unless the environment already says otherwise; the
package calls it first thing. It costs about 5 % of an episode's time.
"""

from __future__ import annotations

import os
import platform
import sys

#: OpenBLAS's kernel on x86-64: SSE3, which every x86-64 CPU has.
OPENBLAS_CORE = "Prescott"
#: numpy's dispatched SIMD targets above its x86-64 baseline (numpy 2.x names).
NUMPY_ABOVE_BASELINE = "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"

#: What :func:`pin` found: "pinned", "set by the environment", "numpy was loaded first"
#: or "not x86-64" (the records' ``versions`` carry it as ``numerics``).
state = "not pinned"


def pin() -> str:
    """Pin OpenBLAS's kernel and numpy's SIMD dispatch (module docstring); returns
    :data:`state`."""
    global state
    if platform.machine().lower() not in ("x86_64", "amd64"):
        state = "not x86-64"
    elif "numpy" in sys.modules:
        state = "numpy was loaded first"
    else:
        own = {"OPENBLAS_CORETYPE": OPENBLAS_CORE, "NPY_DISABLE_CPU_FEATURES": NUMPY_ABOVE_BASELINE}
        theirs = {k for k in own if k in os.environ and os.environ[k] != own[k]}
        for k, v in own.items():
            os.environ.setdefault(k, v)
        state = "set by the environment" if theirs else "pinned"
    return state
