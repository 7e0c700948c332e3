r"""What the ball's figures draw, computed here so that :mod:`catchplan.outputs.plots` only draws.

* :func:`alpha_curves` -- Fig. 6: :math:`U_\alpha(q_1)` along each run of valid contact,
  per model and D, and the q1d for one :math:`\alpha_d`;
* :func:`q1d_curves` -- q1d against D for several :math:`\alpha_d`, per model;
* :func:`knocks` -- Fig. 5: every model's knock at one (q1, D);
* :func:`flights` -- the ball's free flight after the knock for several :math:`\alpha_d`;
* :func:`sensitivities` -- dq1d/dp per D (:func:`catchplan.ball.sensitivity.sensitivity`).

Each returns a frozen dataclass that holds the parameters it was computed for, so a
figure can name its set-up.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..params import GRAVITY, Params
from . import forward, inverse
from .models import BALL_MODELS, DEFAULT_BALL_MODEL
from .sensitivity import Sensitivity


@dataclass(frozen=True)
class AlphaCurve:
    """One D under one model: each run's q1 [deg] and wrapped U_alpha [deg] (NaN where it
    wraps, so a line breaks there), and the q1d [deg] for the figure's alpha_d (NaN:
    unreachable)."""

    D: float
    runs: tuple[tuple[np.ndarray, np.ndarray], ...]
    q1d_deg: float


@dataclass(frozen=True)
class AlphaCurves:
    """Fig. 6's data: per model (in order) the curves of every D."""

    p: Params
    alpha_d: float
    Ds: tuple[float, ...]
    curves: Mapping[str, tuple[AlphaCurve, ...]]

    @property
    def models(self) -> list[str]:
        return list(self.curves)


def alpha_curves(p: Params, Ds: Sequence[float], alpha_d: float = 0.0,
                 models: Sequence[str] | None = None) -> AlphaCurves:
    """:class:`AlphaCurves` for drop offsets ``Ds`` [m] and ``alpha_d`` [rad] under
    ``models`` (default: every registered ball model)."""
    models = list(models or BALL_MODELS.names())
    out = {}
    for model in models:
        rows = []
        for D in Ds:
            runs = []
            for br in inverse.branches(D, p, model):
                a = np.degrees(forward.wrap(br.alpha))
                a[np.abs(np.diff(a, prepend=a[0])) > 180] = np.nan
                runs.append((np.degrees(br.q1), a))
            inv = inverse.q1d(alpha_d, D, p, model)
            rows.append(AlphaCurve(D, tuple(runs),
                                   math.degrees(inv.q1d) if inv.reachable else math.nan))
        out[model] = tuple(rows)
    return AlphaCurves(p, alpha_d, tuple(Ds), out)


@dataclass(frozen=True)
class Q1dCurves:
    """q1d [rad] per model: an array (alpha_d, D), NaN where unreachable."""

    p: Params
    alphas: tuple[float, ...]
    Ds: np.ndarray
    q1d: Mapping[str, np.ndarray]


def q1d_curves(p: Params, alphas: Sequence[float], Ds: np.ndarray,
               models: Sequence[str] | None = None) -> Q1dCurves:
    """:class:`Q1dCurves`: every line of a model solved together (elementwise: each as
    found alone)."""
    models = list(models or BALL_MODELS.names())
    a = np.asarray(alphas, dtype=float)[:, None]
    return Q1dCurves(p, tuple(alphas), Ds,
                     {m: inverse.q1d_many(a, Ds[None, :], p, m) for m in models})


@dataclass(frozen=True)
class Knocks:
    """Every model's knock (:class:`catchplan.ball.forward.Knock`) at one (q1, D)."""

    p: Params
    D: float
    q1: float
    by_model: Mapping[str, forward.KnockState]


def knocks(p: Params, D: float, q1: float, models: Sequence[str] | None = None) -> Knocks:
    """:class:`Knocks`; :class:`catchplan.ball.Unreachable` where the finger does not meet
    the ball with its tip at (q1, D)."""
    models = list(models or BALL_MODELS.names())
    ks = {m: forward.knock(q1, D, p, m) for m in models}
    if not bool(ks[models[0]].valid):
        raise inverse.Unreachable(
            f"q1={math.degrees(q1):g} deg at D={D * 100:g} cm gives no valid knock (the "
            f"finger does not meet the ball with its tip there)")
    return Knocks(p, D, q1, ks)


@dataclass(frozen=True)
class Flight:
    """The ball after the knock toward ``alpha_d``: q1d, the centre at the contact (x0,
    y0) [m], its velocity (ux, uy) [m/s] and its free flight (x, y) at the times given."""

    alpha_d: float
    index: int  # its place among the alpha_d asked (the figure's colour)
    q1d: float
    x0: float
    y0: float
    ux: float
    uy: float
    x: np.ndarray
    y: np.ndarray


@dataclass(frozen=True)
class Flights:
    p: Params
    D: float
    model: str
    duration: float
    dt: float
    t: np.ndarray
    flights: tuple[Flight, ...]  # the reachable alpha_d only


def flights(p: Params, D: float, alphas: Sequence[float], model: str = DEFAULT_BALL_MODEL,
            duration: float = 0.06, dt: float = 0.005) -> Flights:
    """:class:`Flights`: for each reachable ``alpha_d`` [rad] the knock at its q1d and the
    free fall after it for ``duration`` [s], every ``dt``;
    :class:`catchplan.ball.Unreachable` where none is reachable."""
    t = np.arange(0.0, duration + dt / 2, dt)
    out = []
    for i, a in enumerate(alphas):
        inv = inverse.q1d(a, D, p, model)
        if not inv.reachable:
            continue
        k = forward.knock(inv.q1d, D, p, model)
        x0, y0 = -D, float(k.ball_y)
        ux, uy = float(k.u_out_x), float(k.u_out_y)
        out.append(Flight(a, i, inv.q1d, x0, y0, ux, uy, x0 + ux * t,
                          y0 + uy * t - 0.5 * GRAVITY * t * t))
    if not out:
        raise inverse.Unreachable(f"no alpha_d of {[round(math.degrees(a), 1) for a in alphas]} "
                                  f"deg is reachable at D={D * 100:g} cm")
    return Flights(p, D, model, duration, dt, t, tuple(out))


@dataclass(frozen=True)
class Sensitivities:
    """dq1d/dp per D (:class:`catchplan.ball.sensitivity.Sensitivity`, in the order given)."""

    p: Params
    alpha_d: float
    model: str
    rows: Mapping[float, Sensitivity]


def sensitivities(p: Params, Ds: Sequence[float], alpha_d: float, model: str,
                  progress: Callable[[int, int], None] | None = None) -> Sensitivities:
    """:class:`Sensitivities`; ``progress(done, total)`` after each D (a numerically
    solved model takes seconds a D)."""
    from . import sensitivity as sens

    rows = {}
    for i, D in enumerate(Ds, 1):
        rows[D] = sens.sensitivity(alpha_d, D, p, model)
        if progress is not None:
            progress(i, len(Ds))
    return Sensitivities(p, alpha_d, model, rows)
