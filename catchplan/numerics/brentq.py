r"""Brent's method for one scalar root, step for step as ``scipy.optimize.brentq``.

A command that needs one scalar root (the ``compliant`` ball model's damping ratio) should
not pay for importing ``scipy.optimize`` (about 0.3 s, half the import floor of numpy and
scipy). This is scipy's C routine (``scipy/optimize/Zeros/brentq.c``, Charles Harris's
variant of Brent 1973: inverse quadratic extrapolation on the last three points, secant,
bisection when a step would not shrink the bracket fast enough) written out in Python
floats, every operation in the same order, so that it returns scipy's root to the bit
(``tests/test_brentq.py`` checks it against scipy on many functions).
"""

from __future__ import annotations

import math
from collections.abc import Callable

#: scipy's default relative tolerance, 4 machine epsilons.
RTOL = 4.0 * 2.220446049250313e-16


def brentq(f: Callable[[float], float], xa: float, xb: float, xtol: float = 2e-12,
           rtol: float = RTOL, maxiter: int = 100) -> float:
    """The root of ``f`` in [xa, xb], where ``f(xa)`` and ``f(xb)`` differ in sign.

    Converged when the bracket's half-width is below ``(xtol + rtol |x|) / 2`` or
    ``f(x) == 0``. Raises ``ValueError`` if the ends have the same sign or f is NaN where
    evaluated, and ``RuntimeError`` if ``maxiter`` steps do not converge (scipy's
    behaviour)."""
    def value(x: float) -> float:
        fx = float(f(x))
        if math.isnan(fx):  # as scipy: no answer rather than a wrong one
            raise ValueError(f"The function value at x={x} is NaN; solver cannot continue.")
        return fx

    xpre, xcur = float(xa), float(xb)
    xblk = fblk = spre = scur = 0.0
    fpre, fcur = value(xpre), value(xcur)
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ValueError("f(a) and f(b) must have different signs")
    for _ in range(maxiter):
        if fpre != 0.0 and fcur != 0.0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):  # a good short step
                spre, scur = scur, stry
            else:  # bisect
                spre = scur = sbis
        else:  # bisect
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur = value(xcur)
    raise RuntimeError(f"brentq did not converge in {maxiter} iterations")
