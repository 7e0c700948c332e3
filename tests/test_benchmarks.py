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


def test_bench_episodes_bare_engine_steps_the_worlds_own_sub_steps():
    """The baseline ``bench_episode.py`` divides by steps the world's physics, and a ball
    falls in it (it simulates something, not an empty loop)."""
    from catchplan.params import load

    mod = _load("bench_episode")
    p = load()
    calls = []
    step = mod.World.physics_step

    def counted(self):
        calls.append(self.substeps)
        return step(self)

    mod.World.physics_step = counted
    try:
        assert mod.bare_engine_rtf(p, seconds=0.01) > 0
    finally:
        mod.World.physics_step = step
    assert len(calls) == 10 * calls[0]


def test_bench_cylinders_vision_measures_with_the_targets_locator():
    """``bench_cylinder.py``'s vision section broke when ``vision.measure`` came to take the
    target's ``locate``; it times the measurement as an episode makes it."""
    import sys

    from catchplan.params import load

    sys.path.insert(0, str(BENCH))  # it imports bench_episode, as run from the root
    try:
        t_cyl, t_plain = _load("bench_cylinder").vision_per_frame(load(), 2, 2)
    finally:
        sys.path.remove(str(BENCH))
    assert t_cyl > 0 and t_plain > 0
