r"""What the cylinder's figures draw, computed here so that :mod:`catchplan.outputs.plots` only
draws: :func:`omega_per_impulse` -- :math:`\omega` per unit impulse against
:math:`\theta` under every registered cylinder model, the friction models once per
:math:`\mu`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..params import Params
from .contact import Jammed
from .geometry import geometry
from .models import CYLINDER_MODELS


@dataclass(frozen=True)
class OmegaCurves:
    """omega per unit impulse [rad/s per N s] at ``thetas`` [rad]: ``plain`` the models
    without friction (name, values); ``friction`` the others, models whose curves are
    another's to the bit named together (names, one curve per mu of ``mus``); ``off`` the
    thetas where the fingers' lines miss the cylinder's side."""

    p: Params
    thetas: np.ndarray
    mus: tuple[float, ...]
    plain: tuple[tuple[str, list[float]], ...]
    friction: tuple[tuple[list[str], list[list[float]]], ...]
    off: tuple[float, ...]


def omega_per_impulse(p: Params, thetas: np.ndarray,
                      mus: Sequence[float] = (0.2, 0.5, 1.0)) -> OmegaCurves:
    """:class:`OmegaCurves` under every registered model (``staggered``'s and ``cascade``'s
    planned strikes are ``coulomb``'s, so they share its curves)."""
    models = CYLINDER_MODELS.items()
    plain = tuple((n, [m.omega_per_impulse(t, p) for t in thetas])
                  for n, m in models if not m.uses_friction)
    drawn: list[tuple[list[str], list[list[float]]]] = []
    per_mu = [p.replace({"cylinder.mu": mu}) for mu in mus]
    for name, m in ((n, m) for n, m in models if m.uses_friction):
        curves = [[_or_nan(m.omega_per_impulse, t, q) for t in thetas] for q in per_mu]
        same = next((d for d in drawn if np.array_equal(d[1], curves, equal_nan=True)), None)
        if same is not None:
            same[0].append(name)
        else:
            drawn.append(([name], curves))
    off = tuple(t for t in thetas if not geometry(t, p).on_cylinder)
    return OmegaCurves(p, thetas, tuple(mus), plain, tuple(drawn), off)


def _or_nan(fn, *args):
    """fn(*args), or NaN where rigid fingers jam the cylinder (the curve shows a gap)."""
    try:
        return fn(*args)
    except Jammed:
        return math.nan
