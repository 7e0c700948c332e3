"""catchplan.numerics.small: the strike's plain-float linear algebra and polynomial roots,
checked against numpy's LAPACK solvers and against roots built in (known values)."""

import catchplan  # noqa: F401  (before numpy: it pins numpy's kernels)

import cmath
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from catchplan.numerics import small as _small


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6])
def test_solve_equals_lapack(n):
    rng = np.random.default_rng(n)
    for _ in range(50):
        A = rng.normal(size=(n, n)) + n * np.eye(n) * rng.uniform(0.1, 2)
        b = rng.normal(size=n)
        want = np.linalg.solve(A, b)
        got = np.array(_small.solve(A.tolist(), b.tolist()))
        assert np.max(np.abs(got - want)) <= 1e-12 * max(1.0, np.max(np.abs(want)))


def test_solve_pivots_on_a_zero_diagonal():
    # without row exchanges the first pivot is 0
    assert _small.solve([[0.0, 1.0], [1.0, 0.0]], [2.0, 3.0]) == [3.0, 2.0]


def test_singular_is_refused():
    with pytest.raises(ZeroDivisionError):
        _small.solve([[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0])
    with pytest.raises(ZeroDivisionError):
        _small.inverse([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("n", [2, 3, 4])
def test_inverse_and_solve3_equal_lapack(n):
    rng = np.random.default_rng(10 + n)
    for _ in range(50):
        A = rng.normal(size=(n, n))
        A = A @ A.T + rng.uniform(0.05, 3) * np.eye(n)  # an inverse inertia: SPD
        inv = np.array(_small.inverse(A.tolist()))
        assert np.max(np.abs(inv - np.linalg.inv(A))) <= 1e-10 * np.max(np.abs(np.linalg.inv(A)))
        if n == 3:
            b = rng.normal(size=3)
            got = np.array(_small.solve3(A.tolist(), b.tolist()))
            assert np.max(np.abs(got - np.linalg.solve(A, b))) <= 1e-10 * max(
                1.0, np.max(np.abs(np.linalg.solve(A, b))))


def _match(got, want, tol):
    """Every root of ``want`` has one of ``got`` within tol (a matching, not a nearest)."""
    left = list(got)
    assert len(left) == len(want)
    for w in want:
        k = min(range(len(left)), key=lambda i: abs(left[i] - w))
        assert abs(left[k] - w) <= tol * max(1.0, abs(w)), (got, want)
        left.pop(k)


def _from_roots(roots, lead=1.0):
    return (lead * np.poly(roots)).tolist()


_complex = st.complex_numbers(min_magnitude=0.05, max_magnitude=3.0, allow_nan=False,
                              allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(_complex, min_size=1, max_size=4), _complex)
def test_poly_roots_recover_the_roots_a_polynomial_was_built_from(roots, lead):
    """Roots 0.05 to 3 apart from the origin, any leading coefficient: back to 1e-6 (a
    near-double root has sqrt(eps)-size error), or refused (None) for the eigenvalues."""
    spread = min((abs(a - b) for i, a in enumerate(roots) for b in roots[i + 1:]), default=1.0)
    got = _small.poly_roots(_from_roots(roots, lead))
    # refused: the caller asks the companion matrix; the next test checks it rarely happens
    assume(got is not None)
    _match(got, roots, 1e-6 if spread > 1e-3 else 1e-3)


def test_poly_roots_rarely_refuse_and_equal_numpy_roots():
    rng = np.random.default_rng(3)
    refused = 0
    for _ in range(2000):
        deg = int(rng.integers(1, 5))
        c = (rng.normal(size=deg + 1) + 1j * rng.normal(size=deg + 1)).tolist()
        got = _small.poly_roots(c)
        if got is None:
            refused += 1
            continue
        _match(got, np.roots(c), 1e-7)
    assert refused < 20


def test_poly_roots_of_known_polynomials():
    # (z - 1)^2 (z - 2)(z + 3): a double root on the unit circle
    _match(_small.poly_roots(_from_roots([1, 1, 2, -3])), [1, 1, 2, -3], 1e-7)
    # z^4 - 1: the four unit roots
    _match(_small.poly_roots([1, 0, 0, 0, -1]), [1, -1, 1j, -1j], 1e-14)
    # a biquadratic with q = 0 exactly: z^4 - 5 z^2 + 4 = (z^2 - 1)(z^2 - 4)
    _match(_small.poly_roots([1, 0, -5, 0, 4]), [1, -1, 2, -2], 1e-14)
    # leading zeros: a quadratic written as a quartic; a constant has no roots
    _match(_small.poly_roots([0, 0, 1, -3, 2]), [1, 2], 1e-14)
    assert _small.poly_roots([0, 0, 0, 0, 5]) == []
    # the roots of unity of a cubic
    _match(_small.poly_roots([1, 0, 0, -1]), [cmath.exp(2j * math.pi * k / 3) for k in range(3)],
           1e-14)


def test_a_tiny_leading_coefficient_falls_back_to_the_eigenvalues():
    """1e-14 z^4 + (z - 1)(z + 2)(z - 3) or so: the closed form cannot hold the roots near
    the unit circle; poly_roots refuses it, and the strike's quartic is right."""
    from catchplan.cylinder.contact import _quartic_roots

    c = [1e-14] + _from_roots([0.6 + 0.8j, 0.6 - 0.8j, 2.5])
    want = np.roots(c)
    assert _small.poly_roots(c) is None  # the residual check refuses the closed form
    _match(_quartic_roots(*c), want, 1e-7)
    with pytest.raises(ValueError, match="degree"):
        _small.poly_roots([1, 0, 0, 0, 0, 1])
