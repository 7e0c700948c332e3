"""Derived dq1d/dp against finite differences of the solved inverse; the q1 window."""

import math

import pytest

from catchplan import ball
from catchplan.ball import sensitivity as S


@pytest.mark.parametrize("model", ["coulomb", "paper"])
@pytest.mark.parametrize("D,alpha_deg,extra", [
    (0.04, 0.0, {}),
    (0.06, 10.0, {"finger.tip_radius": 0.005, "finger.effective_mass": 0.37}),
    (0.06, -20.0, {"finger.tip_radius": 0.005, "finger.effective_mass": 0.37}),
])
def test_derivatives_match_finite_differences(p, model, D, alpha_deg, extra):
    q = p.replace(extra) if extra else p
    a = math.radians(alpha_deg)
    s = S.sensitivity(a, D, q, model)
    checked = 0
    for r in s.rows:
        if math.isinf(r.value) or r.one_sided:
            continue
        h = abs(r.value) * 1e-5 if r.value else 1e-6
        up = ball.q1d(a, D, q.replace({r.key: r.value + h}), model).q1d
        lo_v = r.value - h if r.value - h >= 0 else r.value
        down = ball.q1d(a, D, q.replace({r.key: lo_v}), model).q1d
        fd = (up - down) / (r.value + h - lo_v)
        assert r.dq1d_dp == pytest.approx(fd, rel=1e-4, abs=1e-6), r.key
        checked += 1
    assert checked >= 8


@pytest.mark.parametrize("model", ["coulomb", "paper"])
@pytest.mark.parametrize("q1_deg,D,extra", [
    (-40.0, 0.04, {}), (-55.0, 0.06, {"finger.effective_mass": 0.37}),
    (-30.0, 0.03, {"contact.mu": 0.4, "finger.effective_mass": 0.5})])
def test_central_differences_are_the_derived_sensitivity(p, model, q1_deg, D, extra):
    """A numeric model's dU_alpha/dp (central differences of its knock) against the
    symbolic derivatives of the derived models, on their own knock: 1e-6."""
    from catchplan.ball.forward import model_args
    from catchplan.ball.models import SENSITIVITY_OUTPUTS, central_sensitivity

    q = p.replace(extra) if extra else p
    m = ball.BALL_MODELS.get(model)
    args = (math.radians(q1_deg), D, *model_args(q).values())
    want = dict(zip(SENSITIVITY_OUTPUTS, m.sensitivity(*args)))
    got = dict(zip(SENSITIVITY_OUTPUTS, central_sensitivity(m.knock, *args)))
    for name in SENSITIVITY_OUTPUTS:
        assert float(got[name]) == pytest.approx(float(want[name]), rel=1e-6, abs=1e-9), name


def test_the_default_model_has_a_sensitivity_row_for_every_parameter(p):
    """routh (solved numerically) answers the sensitivity table too; it does not read
    finger.effective_mass (its finger is the chain's), so that row is 0."""
    s = S.sensitivity(0.0, 0.04, p, "routh")
    rows = {r.key: r for r in s.rows}
    assert rows["finger.effective_mass"].dq1d_dp == 0.0
    assert all(math.isfinite(r.dq1d_dp) for r in s.rows)
    assert abs(rows["finger.l1"].dq1d_dp) > 1.0  # rad per m: the geometry moves q1d


def test_window_matches_the_linearised_width(p):
    s = S.sensitivity(0.0, 0.04, p, "coulomb", delta=math.radians(0.5))
    linear = 2 * s.delta / abs(s.dalpha_dq1)
    assert s.window_width == pytest.approx(linear, rel=0.02)
    assert s.window[0] < s.q1d < s.window[1]


def test_one_sided_where_coulomb_changes_branch(p):
    """At the alpha_d where the coulomb contact switches from slip to stick, a small change
    of mu switches the branch: that row is one-sided; well away from it none is."""
    def stick(a):
        return bool(ball.knock(ball.q1d(a, 0.04, p, "coulomb").q1d, 0.04, p, "coulomb").stick)

    lo, hi = math.radians(-10), math.radians(5)
    assert stick(lo) != stick(hi)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if stick(mid) == stick(lo):
            lo = mid
        else:
            hi = mid
    at = S.sensitivity(hi, 0.04, p, "coulomb")
    assert {r.key for r in at.rows if r.one_sided} >= {"contact.mu"}
    far = S.sensitivity(math.radians(-30), 0.04, p, "coulomb")
    assert not any(r.one_sided for r in far.rows)


def test_unreachable_is_an_error(p):
    with pytest.raises(ball.Unreachable):
        S.sensitivity(math.radians(-80), 0.04, p, "coulomb")
