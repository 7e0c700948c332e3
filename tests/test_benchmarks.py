"""The benchmarks still run against the library they time (a benchmark that no longer
runs measures nothing): the cheap one at a small size, its answers checked. Speed itself is
not asserted here (benchmarks/README.md)."""

import importlib.util
from pathlib import Path

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_bench_inverse_runs_and_its_two_solvers_agree(capsys):
    """``bench_inverse.py`` broke once when ``model_args`` grew the hand's arguments (its
    scalar baseline took them all); it now passes the scalar f only the impact's."""
    _, err = _load("bench_inverse").main(300)
    assert err < 1e-12
    assert "speed-up" in capsys.readouterr().out
