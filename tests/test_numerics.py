"""The numerics are pinned before numpy loads (catchplan._numerics): the same record on
any x86-64 CPU. A process that loads numpy first says so in its records' versions."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

from catchplan import _numerics
from catchplan.versions import versions

x86 = pytest.mark.skipif(platform.machine().lower() not in ("x86_64", "amd64"),
                         reason="the pins are x86-64's")


@x86
def test_this_process_runs_the_pinned_kernels():
    from numpy._core._multiarray_umath import __cpu_features__

    assert versions()["numerics"] == _numerics.state == "pinned"
    assert os.environ["OPENBLAS_CORETYPE"] == _numerics.OPENBLAS_CORE
    for feature in _numerics.NUMPY_ABOVE_BASELINE.split():
        assert not __cpu_features__.get(feature, False), feature


def _first(imports: str, opt_out: str | None = None) -> subprocess.CompletedProcess:
    """A fresh process that runs ``imports`` (statements, ``;``-separated) in that order and
    prints its numerics."""
    code = f"{imports}; from catchplan.versions import versions; print(versions()['numerics'])"
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", _numerics.OPT_OUT)}
    if opt_out is not None:
        env[_numerics.OPT_OUT] = opt_out
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, check=True)


PIN = "import catchplan; catchplan.pin_numerics()"


@x86
def test_numpy_loaded_first_is_said_not_hidden():
    """In the records and, once, as a warning from the pin; not where the pin comes first
    (the control) or where the environment opted out."""
    late = _first(f"import numpy; {PIN}")
    assert late.stdout.strip() == "numpy was loaded first"
    assert "RuntimeWarning: numpy was imported before catchplan.pin_numerics()" in late.stderr
    assert late.stderr.count("RuntimeWarning") == 1
    early = _first(f"{PIN}; import numpy")
    assert (early.stdout.strip(), early.stderr) == ("pinned", "")
    assert "RuntimeWarning" not in _first(f"import numpy; {PIN}", opt_out="native").stderr


@x86
def test_importing_catchplan_changes_nothing_the_pin_is_a_call():
    """The package's import leaves the environment and numpy's kernels alone; its records
    then say so. The command line pins first thing."""
    code = ("import os, catchplan, numpy; from catchplan.versions import versions; "
            "print(os.environ.get('OPENBLAS_CORETYPE')); print(versions()['numerics'])")
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", _numerics.OPT_OUT)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         check=True).stdout.splitlines()
    assert out == ["None", "not pinned"]
    cli = subprocess.run([str(Path(sys.executable).with_name("catchplan")), "table", "--D", "4",
                          "--alpha", "0", "--format", "json"], capture_output=True, text=True,
                         env=env, check=True)
    assert '"numerics": "pinned"' in cli.stdout


def _numerics_of(env_changes: dict[str, str]) -> list[str]:
    """state, OPENBLAS_CORETYPE and the overridden values of a fresh process that imports
    catchplan first, in this environment changed by ``env_changes``."""
    code = ("import os, catchplan; catchplan.pin_numerics(); from catchplan import _numerics; "
            "print(_numerics.state); print(os.environ.get('OPENBLAS_CORETYPE')); "
            "print(sorted(_numerics.overridden.items()))")
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", _numerics.OPT_OUT)}
    env.update(env_changes)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, check=True).stdout.splitlines()


@x86
def test_a_machines_own_openblas_coretype_is_pinned_over():
    """A CI image exported OPENBLAS_CORETYPE=Haswell and 7 replay tests failed; the pin
    now replaces it (and keeps what it replaced)."""
    state, core, over = _numerics_of({"OPENBLAS_CORETYPE": "Haswell"})
    assert (state, core) == ("pinned", _numerics.OPENBLAS_CORE)
    assert over == str([("OPENBLAS_CORETYPE", "Haswell")])


@x86
def test_catchplan_numerics_native_keeps_the_environments_choice():
    state, core, over = _numerics_of({"OPENBLAS_CORETYPE": "Haswell",
                                      _numerics.OPT_OUT: "native"})
    assert (state, core, over) == (f"native ({_numerics.OPT_OUT})", "Haswell", "[]")


def test_a_replay_under_other_numerics_than_the_lines_warns():
    """A script that imported numpy before catchplan.pin_numerics() replays a line under
    other numerics than it was made with: the replay warns before it runs (the record may
    differ in the last bits, which a trial amplifies). Under the line's own numerics
    nothing is said."""
    import warnings

    from catchplan.validation.sweep import pool

    here = _numerics.current()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        pool.warn_other_numerics({"versions": {"numerics": here}})  # silent
        pool.warn_other_numerics({"versions": {}})  # a line that predates the field
    other = "not pinned" if here != "not pinned" else "pinned"
    with pytest.warns(RuntimeWarning, match=f"numerics are {here!r}, the line's {other!r}"):
        pool.warn_other_numerics({"versions": {"numerics": other}})
