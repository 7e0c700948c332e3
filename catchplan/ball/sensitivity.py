r"""How much q1d moves with each parameter, and how much q1 error a catch tolerates.

eq 13 defines q1d implicitly by :math:`f(q_{1d}, D; p) = \alpha_d`, so

.. math:: \frac{\partial q_{1d}}{\partial p} = -\frac{\partial f / \partial p}
          {\partial f / \partial q_1},

with both partial derivatives derived symbolically (``catchplan.derive.ball.sensitivity``,
compiled into ``catchplan._generated.ball_sensitivity``). Under ``coulomb`` the
derivative is that of the branch in effect (stick or slip); where a small change of the
parameter would switch the branch the derivative is one-sided, and the row says so.

The *window* is the range of q1 around q1d that keeps U_alpha within +-delta of alpha_d
(solved exactly, eq 13 at alpha_d -+ delta), and the same window as a timing tolerance:
window / ``finger.speed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import CatchplanError
from ..params import GRAVITY, Params
from . import inverse
from .forward import knock, model_args
from .models import BALL_MODELS, DEFAULT_BALL_MODEL, SENSITIVITY_OUTPUTS

#: (parameter key, unit, generated output) for every row.
ROWS = (
    ("finger.l1", "m", "dalpha_dl1"),
    ("finger.l2", "m", "dalpha_dl2"),
    ("finger.base", "m", "dalpha_dbase"),
    ("finger.tip_radius", "m", "dalpha_dtip_radius"),
    ("finger.speed", "rad/s", "dalpha_dspeed"),
    ("contact.e", "1", "dalpha_de"),
    ("contact.mu", "1", "dalpha_dmu"),
    ("drop.height", "m", "dalpha_dV"),
    ("finger.effective_mass", "kg", "dalpha_dinv_m"),
)

#: Relative step used to test whether a coulomb contact switches branch.
BRANCH_STEP = 1e-3


@dataclass(frozen=True)
class Row:
    """dq1d/dp [rad per unit of p] for one parameter; ``one_sided`` where the coulomb
    contact switches between stick and slip within +-BRANCH_STEP of p."""

    key: str
    unit: str
    value: float
    dq1d_dp: float
    one_sided: bool


@dataclass(frozen=True)
class Sensitivity:
    """Every parameter's row at one (alpha_d, D), and the q1 window for +-delta."""

    D: float
    alpha_d: float
    model: str
    q1d: float
    dalpha_dq1: float
    stick: bool
    rows: tuple[Row, ...]
    delta: float
    window: tuple[float, float]

    @property
    def window_width(self) -> float:
        return self.window[1] - self.window[0]


def _outputs(model: str, q1d: float, D: float, p: Params) -> dict[str, float]:
    m = BALL_MODELS.get(model)
    args = model_args(p)
    with np.errstate(invalid="ignore", divide="ignore"):
        vals = m.sensitivity(q1d, D, *args.values())
    if vals is None:
        raise CatchplanError(f"model {model!r} has no derived sensitivity (dU_alpha/dp)")
    return {k: float(v) for k, v in zip(SENSITIVITY_OUTPUTS, vals)}


def method(model: str) -> str:
    """How ``model``'s dU_alpha/dp is found: its ``sensitivity_method`` ("central
    differences" for a model solved numerically), else "derived" (sympy)."""
    return getattr(BALL_MODELS.get(model), "sensitivity_method", "derived")


def _stick(q1: float, D: float, p: Params, model: str) -> bool:
    return bool(knock(q1, D, p, model).stick)


def sensitivity(alpha_d: float, D: float, p: Params, model: str = DEFAULT_BALL_MODEL,
                delta: float = math.radians(1.0)) -> Sensitivity:
    """Sensitivities of q1d at (``alpha_d`` [rad], ``D`` [m]) and the +-``delta`` [rad]
    window. Raises :class:`catchplan.ball.Unreachable` where alpha_d cannot be had."""
    inv = inverse.q1d(alpha_d, D, p, model)
    if not inv.reachable:
        raise inverse.Unreachable(f"alpha_d={math.degrees(alpha_d):g} deg is unreachable at "
                                  f"D={D * 100:g} cm (reachable: "
                                  f"{inverse.describe_ranges(inv.alpha_ranges)})")
    q = inv.q1d
    out = _outputs(model, q, D, p)
    fq = out["dalpha_dq1"]
    stick = _stick(q, D, p, model)
    rows = []
    for key, unit, name in ROWS:
        v = p.get(key)
        dfdp = out[name]
        if key == "drop.height":  # V = sqrt(2 g h)
            dfdp *= GRAVITY / p.drop.speed
        if key == "finger.effective_mass":  # inv_m = 1 / m
            dfdp = 0.0 if math.isinf(v) else -dfdp / (v * v)
        one_sided = False
        if BALL_MODELS.get(model).has_stick and math.isfinite(v) and v != 0.0:
            lo = p.replace({key: v * (1 - BRANCH_STEP)})
            hi = p.replace({key: v * (1 + BRANCH_STEP)})
            one_sided = (_stick(inverse.q1d(alpha_d, D, lo, model).q1d, D, lo, model)
                         != _stick(inverse.q1d(alpha_d, D, hi, model).q1d, D, hi, model))
        rows.append(Row(key, unit, v, -dfdp / fq, one_sided))
    a = inverse.q1d(alpha_d - delta, D, p, model)
    b = inverse.q1d(alpha_d + delta, D, p, model)
    ends = sorted(x for x in (a.q1d, b.q1d) if math.isfinite(x))
    window = (ends[0], ends[-1]) if len(ends) == 2 else (math.nan, math.nan)
    return Sensitivity(D, alpha_d, model, q, fq, stick, tuple(rows), delta, window)
