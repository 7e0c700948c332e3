"""catchplan.numerics.brentq: scipy's brentq written out in Python floats, checked against scipy
itself (the same root to the bit and the same evaluations) and against known roots."""

import catchplan  # noqa: F401  (before numpy: it pins numpy's kernels)

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq as scipy_brentq

from catchplan.numerics.brentq import brentq
from catchplan.numerics import kelvin_voigt


def _outcome(solver, f, a, b, **kw):
    """The root and every point evaluated, or the exception's type (scipy's flat case
    does not converge at 1e-15, and neither must this)."""
    calls = []

    def g(x):
        calls.append(x)
        return f(x)
    try:
        return solver(g, a, b, **kw), calls
    except (ValueError, RuntimeError) as exc:
        return type(exc), calls


#: (function, bracket): smooth, flat, steep, a root at an end, a kink, a tiny scale.
CASES = [
    (lambda x: x * x - 2.0, 0.0, 2.0),
    (lambda x: math.cos(x) - x, 0.0, 1.0),
    (lambda x: (x - 0.3) ** 9, 0.0, 1.0),
    (lambda x: math.exp(40 * x) - 1e5, 0.0, 1.0),
    (lambda x: x, 0.0, 1.0),
    (lambda x: abs(x - 0.123) - 0.01, 0.123, 1.0),
    (lambda x: math.atan(1e6 * (x - 0.7)), -3.0, 5.0),
    (lambda x: 1e-300 * (x - 1e-3), -1.0, 1.0),
]


@pytest.mark.parametrize("xtol", [2e-12, 1e-15, 1e-6])
@pytest.mark.parametrize("case", range(len(CASES)))
def test_same_root_and_evaluations_as_scipy(case, xtol):
    f, a, b = CASES[case]
    # step for step (every point evaluated), not only the same end
    assert _outcome(brentq, f, a, b, xtol=xtol) == _outcome(scipy_brentq, f, a, b, xtol=xtol)


@settings(max_examples=200, deadline=None)
@given(st.floats(-5, 5), st.floats(0.01, 3), st.floats(0.2, 40), st.floats(-1, 1))
def test_random_cubics_as_scipy(root, width, scale, skew):
    def f(x):
        return scale * (x - root) * (1 + skew * (x - root) ** 2 / (1 + width))
    a, b = root - width, root + 0.7 * width
    assert _outcome(brentq, f, a, b) == _outcome(scipy_brentq, f, a, b)


def test_the_compliant_models_damping_ratios_as_scipy():
    # e above about 0.21, where the bracket is (1e-12, 0.7) (every committed record's)
    for e in [0.22, 0.5, 0.693, 0.75, 0.9, 0.999]:
        kelvin_voigt.damping_ratio.cache_clear()
        z, tau = kelvin_voigt.damping_ratio(e)
        want = scipy_brentq(lambda z: kelvin_voigt.no_pull_end(z)[1] - e, 1e-12, 0.7, xtol=1e-15)
        assert z == want
        assert kelvin_voigt.no_pull_end(z)[1] == pytest.approx(e, abs=1e-13)


def test_known_root():
    assert brentq(lambda x: x * x - 2.0, 0.0, 2.0, xtol=1e-15) == pytest.approx(math.sqrt(2),
                                                                               abs=2e-15)


def test_same_signs_and_no_convergence_are_refused():
    with pytest.raises(ValueError):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)

    def tiny(x):  # the same sign, though the product of the ends underflows to 0
        return 1e-200 * (x + 2.0)
    assert _outcome(brentq, tiny, 0.0, 1.0) == _outcome(scipy_brentq, tiny, 0.0, 1.0)
    assert _outcome(brentq, tiny, 0.0, 1.0)[0] is ValueError
    with pytest.raises(RuntimeError):
        brentq(lambda x: (x - 0.3) ** 9, 0.0, 1.0, maxiter=3)


def test_a_nan_is_refused_as_scipy_refuses_it():
    def f(x):
        return math.nan if 0.4 < x < 0.6 else x - 0.5
    assert _outcome(brentq, f, 0.0, 1.0) == _outcome(scipy_brentq, f, 0.0, 1.0)
    assert _outcome(brentq, f, 0.0, 1.0)[0] is ValueError
