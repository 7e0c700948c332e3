"""The figures' data: computed in the core (catchplan.ball.curves, catchplan.cylinder.curves)
against the functions they come from, and drawn by plots.py as given (which evaluates no
model itself)."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from catchplan import ball
from catchplan.outputs import plots
from catchplan.ball import curves
from catchplan.params import GRAVITY

PLOTS = Path(plots.__file__)


def test_alpha_curves_are_the_inverse_and_the_runs(p):
    data = curves.alpha_curves(p, [0.04, 0.06], 0.0, ["paper", "routh"])
    assert data.models == ["paper", "routh"]
    for model in data.models:
        for c in data.curves[model]:
            want = ball.q1d(0.0, c.D, p, model)
            assert c.q1d_deg == pytest.approx(math.degrees(want.q1d), abs=1e-12)
            assert len(c.runs) == len(ball.branches(c.D, p, model))


def test_fig6_draws_the_curves_it_is_given(p):
    data = curves.alpha_curves(p, [0.04], 0.0, ["routh"])
    fig = plots.fig_alpha_q1(data, [(0.04, -44.0, 1.0)], "a knock")
    (ax,) = [a for a in fig.axes if a.get_title().startswith("model routh")]
    q1, a = data.curves["routh"][0].runs[0]
    line = ax.get_lines()[0]
    np.testing.assert_array_equal(line.get_xdata(), q1)
    np.testing.assert_array_equal(line.get_ydata(), a)
    assert any(ln.get_label() == "a knock" for ln in ax.get_lines())


def test_a_flight_starts_at_the_contact_and_falls_freely(p):
    data = curves.flights(p, 0.06, [0.0, math.radians(20)], "routh")
    assert [f.index for f in data.flights] == [0, 1]
    for f in data.flights:
        k = ball.knock(f.q1d, 0.06, p, "routh")
        assert (f.x[0], f.y[0]) == pytest.approx((-0.06, float(k.ball_y)))
        t = data.t[-1]
        assert f.y[-1] == pytest.approx(f.y0 + f.uy * t - 0.5 * GRAVITY * t * t)
    with pytest.raises(ball.Unreachable):
        curves.flights(p, 0.06, [math.radians(-89)], "routh")


def test_an_impossible_knock_is_refused_before_any_drawing(p):
    with pytest.raises(ball.Unreachable):
        curves.knocks(p, 0.06, math.radians(40), ["routh"])


def test_plots_evaluates_no_model():
    """No call in plots.py reaches into a model: the knock, the inverse, the runs of
    contact, the sensitivity, a strike's omega."""
    banned = {"q1d", "q1d_many", "knock", "branches", "alpha", "sensitivity",
              "omega_per_impulse", "strike", "alpha_ranges"}
    calls = [n.func.attr for n in ast.walk(ast.parse(PLOTS.read_text()))
             if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)]
    assert not banned & set(calls), banned & set(calls)
