r"""Small dense problems in plain Python floats: linear systems of a few unknowns and the
roots of a polynomial of degree four or less.

The cylinder's strike solves 3 x 3 and 6 x 6 systems and a quartic a few hundred times per
plan. At that size numpy's per-call overhead (about 10 us for ``numpy.linalg.solve``,
30 us for ``eigvals``) outweighs the arithmetic by far, so these work on lists and
tuples instead. Nothing here is specific to the cylinder.
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Sequence
from typing import Any


def rows(A) -> tuple[tuple[float, ...], ...]:
    """A matrix (an array or nested sequences, any shape) as a tuple of row tuples of
    floats: what the functions here take, and hashable."""
    return tuple(tuple(float(x) for x in row) for row in A)


def matvec3(A: Any, x: Any) -> tuple[float, float, float]:
    """A x for a 3 x 3 ``A`` (rows: an array or nested sequences)."""
    x0, x1, x2 = float(x[0]), float(x[1]), float(x[2])
    r0, r1, r2 = (row[0] * x0 + row[1] * x1 + row[2] * x2 for row in A)
    return r0, r1, r2


def matmul3(A: Sequence[Sequence[float]], B: Sequence[Sequence[float]]) -> list[list[float]]:
    """A B for 3 x 3 ``A`` and ``B`` (rows)."""
    (b00, b01, b02), (b10, b11, b12), (b20, b21, b22) = B
    return [[a0 * b00 + a1 * b10 + a2 * b20, a0 * b01 + a1 * b11 + a2 * b21,
             a0 * b02 + a1 * b12 + a2 * b22] for a0, a1, a2 in A]


def solve(A: Sequence[Sequence[float]], b: Sequence[float]) -> list[float]:
    """x with A x = b: Gaussian elimination with partial pivoting.

    ``A`` is n x n (rows), ``b`` has n entries. Raises ZeroDivisionError where a pivot
    is exactly zero (A singular).
    """
    n = len(b)
    M = [[float(a) for a in row] + [float(bi)] for row, bi in zip(A, b)]
    for k in range(n):
        piv, big = k, abs(M[k][k])
        for r in range(k + 1, n):
            if abs(M[r][k]) > big:
                piv, big = r, abs(M[r][k])
        if big == 0.0:
            raise ZeroDivisionError("singular matrix")
        if piv != k:
            M[k], M[piv] = M[piv], M[k]
        rk = M[k]
        for r in range(k + 1, n):
            row = M[r]
            f = row[k] / rk[k]
            if f != 0.0:
                for col in range(k + 1, n + 1):
                    row[col] -= f * rk[col]
    x = [0.0] * n
    for k in range(n - 1, -1, -1):
        row = M[k]
        s = row[n]
        for col in range(k + 1, n):
            s -= row[col] * x[col]
        x[k] = s / row[k]
    return x


def inverse(A: Sequence[Sequence[float]]) -> list[list[float]]:
    """A^-1 (n x n, rows): the adjugate over the determinant for 3 x 3, else a column at
    a time by :func:`solve`."""
    n = len(A)
    if n == 3:
        (a, b, c), (d, e, f), (g, h, i) = A
        co = [[e * i - f * h, c * h - b * i, b * f - c * e],
              [f * g - d * i, a * i - c * g, c * d - a * f],
              [d * h - e * g, b * g - a * h, a * e - b * d]]
        det = a * co[0][0] + b * co[1][0] + c * co[2][0]
        if det == 0.0:
            raise ZeroDivisionError("singular matrix")
        return [[x / det for x in row] for row in co]
    cols = [solve(A, [1.0 if r == c else 0.0 for r in range(n)]) for c in range(n)]
    return [[cols[c][r] for c in range(n)] for r in range(n)]


def solve3(A: Sequence[Sequence[float]], b: Sequence[float]) -> list[float]:
    """x with A x = b for a 3 x 3 ``A`` (rows), by :func:`inverse`'s adjugate: for the
    well-conditioned (symmetric positive definite) inverse inertias of the strike."""
    inv = inverse(A)
    return [row[0] * b[0] + row[1] * b[1] + row[2] * b[2] for row in inv]


def _horner(coeffs: Sequence[complex], z: complex) -> tuple[complex, complex]:
    """The polynomial (highest power first) and its derivative at ``z``."""
    p, dp = 0j, 0j
    for c in coeffs:
        dp = dp * z + p
        p = p * z + c
    return p, dp


def _size(mags: Sequence[float], r: float) -> float:
    """The sum of the terms' magnitudes at ``|z| = r`` (``mags``: the coefficients')."""
    out = 0.0
    for m in mags:
        out = out * r + m
    return out


def _quadratic(b: complex, c: complex) -> list[complex]:
    """Roots of z^2 + b z + c, without cancellation."""
    d = cmath.sqrt(b * b - 4 * c)
    q = -0.5 * (b + d) if abs(b + d) >= abs(b - d) else -0.5 * (b - d)
    return [q, c / q] if q != 0 else [0j, 0j]


def _cubic(a: complex, b: complex, c: complex) -> list[complex]:
    """Roots of z^3 + a z^2 + b z + c (Cardano on the depressed cubic)."""
    p = b - a * a / 3
    q = 2 * a * a * a / 27 - a * b / 3 + c
    d = cmath.sqrt(q * q / 4 + p * p * p / 27)
    u3 = -q / 2 + d if abs(-q / 2 + d) >= abs(-q / 2 - d) else -q / 2 - d
    if u3 == 0:
        return [-a / 3] * 3  # p = q = 0: a triple root
    u = u3 ** (1 / 3)
    out = []
    for k in range(3):
        uk = u * cmath.exp(2j * math.pi * k / 3)
        out.append(uk - p / (3 * uk) - a / 3)
    return out


def _quartic(a: complex, b: complex, c: complex, d: complex) -> list[complex]:
    """Roots of z^4 + a z^3 + b z^2 + c z + d (Ferrari)."""
    p = b - 3 * a * a / 8
    q = c - a * b / 2 + a * a * a / 8
    r = d - a * c / 4 + a * a * b / 16 - 3 * a ** 4 / 256
    shift = -a / 4
    if q == 0:  # biquadratic in the depressed variable
        ys = [s for y2 in _quadratic(p, r) for s in (cmath.sqrt(y2), -cmath.sqrt(y2))]
        return [y + shift for y in ys]
    # (y^2 + p/2 + m)^2 = (s y - q / (2 s))^2 with s^2 = 2m, m a root of the resolvent
    m = max(_cubic(p, p * p / 4 - r, -q * q / 8), key=abs)
    s = cmath.sqrt(2 * m)
    ys = _quadratic(s, p / 2 + m - q / (2 * s)) + _quadratic(-s, p / 2 + m + q / (2 * s))
    return [y + shift for y in ys]


def poly_roots(coeffs: Sequence[complex], polish: int = 3,
               rtol: float = 1e-9) -> list[complex] | None:
    """Every root of the polynomial ``coeffs`` (highest power first, degree <= 4), in
    closed form, each not yet satisfying the polynomial to ``rtol`` polished by up to
    ``polish`` Newton steps; fewer where the leading coefficients vanish, as
    :func:`numpy.roots` does.

    Returns None where a root does not satisfy the polynomial to ``rtol`` of the sum of
    its terms' magnitudes there (the closed forms lose accuracy where the leading
    coefficient is tiny against the others): the caller then asks an eigenvalue solver.
    """
    cs = [complex(x) for x in coeffs]
    while cs and cs[0] == 0:
        cs.pop(0)
    n = len(cs) - 1
    if n < 1:
        return []
    if n > 4:
        raise ValueError(f"degree {n} > 4")
    mon = [x / cs[0] for x in cs[1:]]
    roots = ([-mon[0]] if n == 1 else _quadratic(*mon) if n == 2 else _cubic(*mon) if n == 3
             else _quartic(*mon))
    mags = [abs(c) for c in cs]
    out = []
    for z in roots:
        val, der = _horner(cs, z)
        tol = rtol * _size(mags, abs(z))
        for _ in range(polish if abs(val) > tol else 0):
            if der == 0:
                break
            nz = z - val / der
            nval, nder = _horner(cs, nz)
            if abs(nval) >= abs(val):
                break
            z, val, der = nz, nval, nder
            tol = rtol * _size(mags, abs(z))
            if abs(val) <= tol:
                break
        if not abs(val) <= tol:
            return None
        out.append(z)
    return out
