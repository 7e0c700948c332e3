"""Numerics that do not depend on the CPU: the same seed, the same record on any x86-64.

A simulated catch amplifies last-bit differences (docs/engines.md, "Simulator facts": determinism), and two
libraries under numpy choose their code by the CPU they run on: OpenBLAS its kernels
(``dot``, ``@``, ``lstsq`` sum in another order on an AVX-512 core than on an AVX2 one),
numpy its SIMD loops (``exp``, ``sin`` and reductions above the x86-64-v2 baseline). Measured:
the committed records of a machine with AVX-512 did not replay on an AMD EPYC without it
(7 of 14 replay tests), and ``OPENBLAS_CORETYPE`` alone moved a record.

:func:`pin` fixes both before numpy is loaded -- OpenBLAS to one kernel every x86-64 CPU
runs, numpy to its baseline loops -- over whatever the environment says: a machine that
exports its own ``OPENBLAS_CORETYPE`` (measured: ``Haswell`` in a CI image, which failed 7
of the 18 replay tests) gets the records' kernels all the same. ``CATCHPLAN_NUMERICS=native``
keeps the environment's and the CPU's choice (faster BLAS for someone who does not need
the committed records to replay); the records then say so. It costs about 5 % of an
episode's time.

Importing catchplan changes nothing: :func:`catchplan.pin_numerics` is the explicit call,
made first thing by the command line, the tests, the experiments and the benchmarks, and
by a script or notebook that wants the committed records' numerics (before it imports
numpy). :func:`current` says what a process runs, pinned or not (a pool's or a cluster's
worker started with the pin in its environment is pinned).
"""

from __future__ import annotations

import os
import platform
import sys
import warnings

#: OpenBLAS's kernel on x86-64: SSE3, which every x86-64 CPU has.
OPENBLAS_CORE = "Prescott"
#: numpy's dispatched SIMD targets above its x86-64 baseline (numpy 2.x names).
NUMPY_ABOVE_BASELINE = "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"

#: What :func:`pin` puts in the environment before numpy loads.
PIN = {"OPENBLAS_CORETYPE": OPENBLAS_CORE, "NPY_DISABLE_CPU_FEATURES": NUMPY_ABOVE_BASELINE}

#: The environment variable that opts out of the pin (its value ``native``).
OPT_OUT = "CATCHPLAN_NUMERICS"

#: What :func:`pin` found: "pinned", "native (CATCHPLAN_NUMERICS)", "numpy was loaded
#: first" or "not x86-64"; "not pinned" until it is called (:func:`current` is what the
#: records' ``versions`` carry as ``numerics``).
state = "not pinned"
#: The environment's own values that :func:`pin` replaced (name -> value), for the curious.
overridden: dict[str, str] = {}


def pin() -> str:
    """Pin OpenBLAS's kernel and numpy's SIMD dispatch (module docstring); returns
    :data:`state`."""
    global state
    if platform.machine().lower() not in ("x86_64", "amd64"):
        state = "not x86-64"
    elif os.environ.get(OPT_OUT, "").strip().lower() == "native":
        state = f"native ({OPT_OUT})"
    elif "numpy" in sys.modules:
        # numpy read its kernels' environment when it loaded: where that environment is
        # the pin (a process started with it, as a cluster's workers are), it is pinned
        state = "pinned" if all(os.environ.get(k) == v for k, v in PIN.items()) \
            else "numpy was loaded first"
    else:
        overridden.update({k: os.environ[k] for k in PIN
                           if k in os.environ and os.environ[k] != PIN[k]})
        os.environ.update(PIN)
        state = "pinned"
    return state


def current() -> str:
    """This process's numerics: :data:`state` once :func:`pin` ran; before (or never), what
    the process runs all the same -- "pinned" where numpy loaded under the pin's
    environment (a worker started with it), the opt-out or a CPU without the choice as
    :func:`pin` names them, else "not pinned"."""
    if state != "not pinned":
        return state
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return "not x86-64"
    if os.environ.get(OPT_OUT, "").strip().lower() == "native":
        return f"native ({OPT_OUT})"
    if "numpy" in sys.modules and all(os.environ.get(k) == v for k, v in PIN.items()):
        return "pinned"
    return "not pinned"


def environment() -> str:
    """The pin as shell assignments, for starting processes that load numpy before
    catchplan (a Dask worker): ``OPENBLAS_CORETYPE=... NPY_DISABLE_CPU_FEATURES='...'``."""
    return " ".join(f"{k}='{v}'" if " " in v else f"{k}={v}" for k, v in PIN.items())


def warn_if_unpinned() -> None:
    """A :class:`RuntimeWarning` where numpy was imported before :func:`pin` ran (it came
    too late) and the environment did not opt out: that process's records say
    ``numerics = "numpy was loaded first"`` and may not replay the committed ones."""
    if state == "numpy was loaded first" and \
            os.environ.get(OPT_OUT, "").strip().lower() != "native":
        warnings.warn("numpy was imported before catchplan.pin_numerics() ran, so it could "
                      "not pin its kernels: records made in this process may not replay "
                      "the committed ones bit for bit (call it before importing numpy, or "
                      f"set {OPT_OUT}=native to choose the machine's own)", RuntimeWarning,
                      stacklevel=3)
