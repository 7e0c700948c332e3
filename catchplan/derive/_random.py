"""sympy's random draws, fixed for every derivation.

sympy factors multivariate polynomials (inside ``solve`` and ``simplify``) with Wang's
algorithm, which draws its evaluation points from sympy's own unseeded generator
(``sympy.core.random.rng``). The factors are canonical, so a derivation's result does not
depend on the draw, but its running time does: once in this project's test runs,
``knock_geometry(free_tip=True)``'s quadratic took more than 12 minutes in Hensel lifting,
where it takes 3-5 s. :func:`seeded` runs a derivation with the generators at one seed and
gives the caller's state back, so a derivation takes the same path every time.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import ParamSpec, TypeVar

#: The seed every derivation runs with.
SEED = 0

P = ParamSpec("P")
R = TypeVar("R")


def seeded(fn: Callable[P, R]) -> Callable[P, R]:
    """``fn`` with sympy's random generators seeded at :data:`SEED` while it runs (and
    restored after it, so a caller's own draws are not disturbed)."""

    @functools.wraps(fn)
    def run(*args: P.args, **kwargs: P.kwargs) -> R:
        from sympy.core import random as sr

        saved = sr.rng.getstate(), sr._assumptions_rng.getstate()
        sr.seed(SEED)
        try:
            return fn(*args, **kwargs)
        finally:
            sr.rng.setstate(saved[0])
            sr._assumptions_rng.setstate(saved[1])

    return run
