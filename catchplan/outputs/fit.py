"""Calibrate unpublished parameters to reference (D, alpha_d, q1d) points by least squares.

The paper computed two values with its printed model (sec. III-D): at alpha_d = 0,
D = 4 cm gives q1d = -37.4 deg and D = 6 cm gives -54.7 deg. Two points fix two unknowns;
every other unpublished value is an assumption, and :func:`fit_grid` shows how much the
``coulomb`` prediction moves when an assumed value is swept and the free ones refitted.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import ball
from ..params import SPECS, ParamError, Params

#: The paper's computed points: (D [m], alpha_d [rad], q1d [rad]).
PAPER_REFERENCE: tuple[tuple[float, float, float], ...] = (
    (0.04, 0.0, math.radians(-37.4)),
    (0.06, 0.0, math.radians(-54.7)),
)

#: The finger the paper's points were computed with: its model's point contact. A fit to
#: them evaluates the reference model there (``under``) and keeps the fitted values on the
#: user's own finger (the preset's is the simulated hand's 5 mm tip).
PAPER_FINGER: dict[str, float] = {"finger.tip_radius": 0.0}

DEFAULT_FREE = ("finger.base", "contact.e")

#: Residual [deg] charged for a reference point the candidate cannot reach.
UNREACHABLE_PENALTY_DEG = 90.0

#: Physically plausible ranges the report checks a fit against.
PLAUSIBLE = {"contact.e": (0.5, 0.9), "contact.mu": (0.1, 1.0)}


#: The largest reference file read [bytes].
REFERENCE_MAX_BYTES = 1 << 20


def read_reference(path: str | Path) -> list[tuple[float, float, float]]:
    """Reference points from a CSV with columns ``D_cm, alpha_d_deg, q1d_deg``."""
    path = Path(path)
    name = repr(str(path))
    if not path.is_file():
        raise ParamError(f"reference file {name} does not exist or is not a regular file")
    try:
        with open(path, "rb") as fh:
            raw = fh.read(REFERENCE_MAX_BYTES + 1)
        text = raw.decode("utf-8")
    except OSError as exc:
        raise ParamError(f"reference file {name} cannot be read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ParamError(f"reference file {name} is not UTF-8 text (a CSV)") from None
    if len(raw) > REFERENCE_MAX_BYTES or "\x00" in text:
        raise ParamError(f"reference file {name} is not a CSV of reference points")
    rows = list(csv.DictReader(text.splitlines()))
    need = ("D_cm", "alpha_d_deg", "q1d_deg")
    if not rows or any(c not in rows[0] for c in need):
        raise ParamError(f"reference file {str(path)!r} needs columns {', '.join(need)}")
    out = []
    for i, row in enumerate(rows, start=2):
        try:
            vals = [float(row[c]) for c in need]
        except (TypeError, ValueError):
            raise ParamError(f"reference file {path.name} line {i}: not a number in {row}") from None
        if not all(math.isfinite(v) for v in vals):
            raise ParamError(f"reference file {path.name} line {i}: non-finite value in {row}")
        if not 0.0 < vals[0] <= 20.0 or not -180.0 < vals[1] <= 180.0 or abs(vals[2]) > 180.0:
            raise ParamError(f"reference file {path.name} line {i}: D_cm must be in (0, 20], "
                             f"alpha_d_deg in (-180, 180], q1d_deg in [-180, 180]")
        out.append((vals[0] / 100.0, math.radians(vals[1]), math.radians(vals[2])))
    return out


@dataclass(frozen=True)
class FitResult:
    params: Params
    free: tuple[str, ...]
    values: dict[str, float]
    residuals_deg: tuple[float, ...]
    success: bool
    message: str

    @property
    def rms_deg(self) -> float:
        return float(np.sqrt(np.mean(np.square(self.residuals_deg))))

    def implausible(self) -> list[str]:
        """Plausibility checks the fitted set fails, as sentences."""
        out = []
        for key, (lo, hi) in PLAUSIBLE.items():
            v = self.params.get(key)
            if not lo <= v <= hi:
                out.append(f"{key}={v:.3g} is outside the plausible [{lo:g}, {hi:g}]")
        if 2 * self.params.finger.base <= 2 * self.params.ball.radius:
            out.append("the ball does not fit between the two fingers' root joints")
        return out


def residuals_deg(p: Params, reference, model: str) -> np.ndarray:
    out = []
    for D, a, q in reference:
        inv = ball.q1d(a, D, p, model)
        out.append(math.degrees(inv.q1d - q) if inv.reachable else UNREACHABLE_PENALTY_DEG)
    return np.array(out)


def fit(p: Params, free=DEFAULT_FREE, reference=PAPER_REFERENCE, model: str = "paper",
        under: Mapping[str, float] | None = None) -> FitResult:
    """Least-squares fit of the ``free`` keys so that q1d matches ``reference`` [deg].

    ``under``: values the reference points were computed under (:data:`PAPER_FINGER` for
    the paper's), applied while fitting and to the residuals, not to the result, whose
    other values stay ``p``'s."""
    under = dict(under or {})
    from scipy.optimize import least_squares

    free = tuple(free)
    for key in free:
        if key not in SPECS:
            raise ParamError(f"--free: unknown parameter key {key!r}")
    if len(free) > len(reference):
        raise ParamError(f"{len(free)} free parameters cannot be fitted to "
                         f"{len(reference)} reference point(s)")
    x0 = np.array([p.get(k) for k in free], dtype=float)
    lo = np.array([SPECS[k].low for k in free], dtype=float)
    hi = np.array([SPECS[k].high for k in free], dtype=float)
    lo = np.where(np.isfinite(lo), lo, -np.inf)
    hi = np.where(np.isfinite(hi), hi, np.inf)
    eps = 1e-9
    lo_s = np.where(np.isfinite(lo), lo + eps, lo)
    hi_s = np.where(np.isfinite(hi), hi - eps, hi)
    x0 = np.clip(x0, lo_s, hi_s)

    def fun(x):
        try:
            cand = p.replace({**dict(zip(free, x)), **under}, source="fitted")
        except ParamError:
            return np.full(len(reference), UNREACHABLE_PENALTY_DEG)
        return residuals_deg(cand, reference, model)

    scale = np.maximum(np.abs(x0), 1e-3)
    res = least_squares(fun, x0, bounds=(lo_s, hi_s), x_scale=scale, diff_step=1e-6,
                        xtol=1e-12, ftol=1e-12, gtol=1e-12)
    note = f"catchplan fit --free {','.join(free)} --model {model}"
    fitted = p.replace(dict(zip(free, res.x)), source="fitted", note=note)
    r = residuals_deg(fitted.replace(under) if under else fitted, reference, model)
    return FitResult(fitted, free, dict(zip(free, map(float, res.x))), tuple(map(float, r)),
                     bool(res.success), str(res.message))


@dataclass(frozen=True)
class GridRow:
    key: str
    value: float
    result: FitResult
    compare_q1d_deg: tuple[float, ...]  # the compared model's q1d at each reference point
    compare: str = "coulomb"  # the model it is


def fit_grid(p: Params, key: str, values, free=DEFAULT_FREE, reference=PAPER_REFERENCE,
             model: str = "paper", compare: str = "coulomb",
             progress: Callable[[int, int], None] | None = None,
             under: Mapping[str, float] | None = None) -> list[GridRow]:
    """Refit ``free`` for each value of the assumed ``key`` (under ``under``, as
    :func:`fit`); report ``compare``'s q1d on the fitted set.
    ``progress(done, total)`` is called after each value."""
    if key in free:
        raise ParamError(f"--grid {key}: a swept parameter cannot also be free")
    rows = []
    values = list(values)
    for i, v in enumerate(values, 1):
        base = p.replace({key: v}, source="assumed", note="fit grid")
        r = fit(base, free, reference, model, under)
        cq = []
        for D, a, _ in reference:
            inv = ball.q1d(a, D, r.params, compare)
            cq.append(math.degrees(inv.q1d) if inv.reachable else math.nan)
        rows.append(GridRow(key, float(v), r, tuple(cq), compare))
        if progress is not None:
            progress(i, len(values))
    return rows
