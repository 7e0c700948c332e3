r"""The design leaves Python: eq 12 and eq 13 as a header-only C99 file for a controller.

:func:`c_header` writes, for one parameter set and ball impact model, a C99 header that
needs only ``<math.h>``, allocates nothing and loops a bounded number of times:

* ``double catchplan_alpha(double q1_rad, double D_m)`` -- the forward model, eq 12: the
  direction U_alpha of the ball after a knock at root angle q1 [rad] with the ball falling
  D [m] from the hand centre, in (-pi, pi]; NaN where the finger does not meet the ball
  with its tip (the same validity :func:`catchplan.ball.knock` applies);
* ``int catchplan_q1d(double alpha_d_rad, double D_m, double *q1d_rad)`` -- eq 13: the
  lowest root angle in the joint range that sends the ball along alpha_d, as
  ``catchplan table`` reports it; returns ``CATCHPLAN_OK`` (0) and writes the angle, or
  ``CATCHPLAN_UNREACHABLE`` (1) where the table says unreachable, or
  ``CATCHPLAN_BAD_INPUT`` (2) for a non-finite argument.

The knock is printed by :mod:`catchplan.derive.c_code` (``sympy.printing.c``, common
subexpressions eliminated): for ``paper`` and ``coulomb`` the whole derived knock and its
derivative in q1; for the default ``routh`` (and ``stronge``) the derived contact and
finger, the finger's mobility :math:`W = J_c M^{-1} J_c^T` by a 3 x 3 Cholesky solve, the
impulse-space impact in its closed form, and the derivative by a forward difference. The
inverse has two ways:

* the full way follows :mod:`catchplan.ball.inverse` step by step -- the same 0.1 deg grid
  over the joint range, the runs of valid contact with their edges bisected, alpha
  unwrapped along each run, the brackets of alpha_d + 2 pi k, the lowest solved by a
  safeguarded Brent solver (at most ``CATCHPLAN_MAXITER`` iterations); about 0.16 ms;
* the fast way reads a table made at export time (:func:`run_table`: every run's alpha at
  48 root angles, every 0.5 mm of D): where the two tabulated D around the asked one each
  have exactly one root, in the same run, the root is bracketed near the interpolated one,
  the bracket checked at the asked D (valid ends, a true change of sign), and a
  safeguarded Newton step (bisection whenever the step leaves the bracket) finishes it,
  returning once a step is 1e-9 rad or less (the error after it is about
  :math:`|g''/2g'|\,s^2`): 3 derivative evaluations a call where 5 were spent before
  (the step that only confirmed, and bisections where rounding put the last Newton point
  on the bracket's end); ``benchmarks/bench_export.py`` times it;
* an alpha_d outside a cell's bounds (:func:`reject_bounds`: where U_alpha lies at the
  cell's ends and middle, widened by 3 deg and twice its movement over the cell) is
  unreachable at once, without the scan.

Whatever the fast ways cannot settle -- several roots, a check that fails, an alpha_d near
the edge of what is reachable -- goes the full way, so all give the root ``catchplan
table`` reports (a test compares them to 1e-9 rad over a grid with unreachable cells and
two-root cells, and a quarter into every cell near the reachable range's edges).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pathlib import Path

from ..ball import inverse
from ..ball.models import DEFAULT_BALL_MODEL, GENERATED_ARGS
from ..errors import CatchplanError
from ..params import Params

#: Spacing [m] of the export-time table of runs over D.
TABLE_STEP = 0.0005
#: Root angles per run in the export-time table.
SAMPLES = 48


@dataclass(frozen=True)
class RunTable:
    """Per tabulated D (``step`` apart from ``D0``), the runs of valid contact: each run's
    edges [rad] and U_alpha, unwrapped along it, at ``samples`` evenly spaced root angles
    from edge to edge (the fast path's map of where alpha_d lies)."""

    D0: float
    step: float
    width: int
    samples: int
    count: np.ndarray  # (nD,) int: runs at this D (0 .. width; width + 1: too many)
    lo: np.ndarray  # (nD, width)
    hi: np.ndarray
    alpha: np.ndarray  # (nD, width, samples)
    reject_lo: np.ndarray  # (nD - 1,) per cell between two rows: see :func:`reject_bounds`
    reject_hi: np.ndarray


#: The model exported unless told: the one every command uses unless told.
DEFAULT_EXPORT_MODEL = DEFAULT_BALL_MODEL


def exportable() -> list[str]:
    """The ball models ``catchplan export`` can print: those whose C was printed at code
    generation (``_generated/export_c.json``, :mod:`catchplan.derive.c_code`: the derived
    models and the finger-mobility ones; no sympy import)."""
    from .._generated import rendered

    got = rendered("export_c.json")
    if got is None:  # not rendered: the printer says
        from ..derive import c_code

        return sorted(c_code.models())
    return sorted(got)


#: The least widening [rad] of a cell's alpha bounds in :func:`reject_bounds` (3 deg).
REJECT_MARGIN = math.radians(3.0)


def run_table(p: Params, model: str, step: float = TABLE_STEP, width: int = 3,
              samples: int = SAMPLES) -> RunTable:
    """The runs of valid contact over D from 0 to the finger's reach, ``step`` apart, and
    each cell's alpha bounds (:func:`reject_bounds`). Every D's runs are found together
    (:func:`catchplan.ball.inverse.branches_many`: the same runs as one D at a time)."""
    from ..ball.forward import knock

    f = p.finger
    reach = f.base + f.l1 + f.l2 + p.ball.radius + f.tip_radius
    Ds = np.arange(0.0, reach + step, step)
    count = np.zeros(Ds.size, dtype=int)
    lo = np.zeros((Ds.size, width))
    hi = np.zeros((Ds.size, width))
    alpha = np.zeros((Ds.size, width, samples))
    mids = 0.5 * (Ds[:-1] + Ds[1:])
    found = inverse.branches_many(np.concatenate([Ds, mids]), p, model)
    rows, at_mid = found[:Ds.size], found[Ds.size:]
    for j, (D, brs) in enumerate(zip(Ds, rows)):
        count[j] = len(brs) if len(brs) <= width else width + 1
        for r, br in enumerate(brs[:width]):
            lo[j, r], hi[j, r] = br.q1[0], br.q1[-1]
            qs = np.linspace(br.q1[0], br.q1[-1], samples)
            a = knock(qs, float(D), p, model).alpha
            alpha[j, r] = np.unwrap(a) if np.all(np.isfinite(a)) else np.nan
    rlo, rhi = reject_bounds(rows, at_mid)
    return RunTable(0.0, step, width, samples, count, lo, hi, alpha, rlo, rhi)


def _hull(brs) -> tuple[float, float]:
    """The lowest and highest U_alpha [rad] over every run at one D (unwrapped along each
    run, as :func:`catchplan.ball.inverse.brackets` reads them); NaN without a run."""
    if not brs:
        return math.nan, math.nan
    return (min(br.alpha_range[0] for br in brs), max(br.alpha_range[1] for br in brs))


def reject_bounds(rows, mids, margin: float = REJECT_MARGIN) -> tuple[np.ndarray, np.ndarray]:
    r"""Per cell between two tabulated D: bounds [lo, hi] [rad] outside which no
    :math:`\alpha_d + 2\pi k` has a root at any D in the cell, so ``catchplan_q1d``
    answers unreachable without the full scan.

    ``rows`` and ``mids`` are the runs at the cell's two ends and its middle. The bounds
    are the three D's hull of U_alpha (:func:`_hull`), widened by ``margin`` plus twice
    how far the hull moves over the cell (end to end, and the middle off the ends' mean).
    A cell claims nothing (NaN) where one of the three has no run, or the widened hull
    spans a full turn. Inside, :func:`catchplan.ball.inverse.brackets` has a root iff a
    target lies in a run's range, so outside these bounds the full way finds none (a test
    asks a quarter into every cell, 0.5-12 deg either side of the reachable range's
    ends).
    """
    n = len(mids)
    lo, hi = np.full(n, math.nan), np.full(n, math.nan)
    for j in range(n):
        (a0, b0), (am, bm), (a1, b1) = _hull(rows[j]), _hull(mids[j]), _hull(rows[j + 1])
        if not all(math.isfinite(x) for x in (a0, b0, am, bm, a1, b1)):
            continue
        move = max(abs(a1 - a0), abs(b1 - b0), abs(am - 0.5 * (a0 + a1)),
                   abs(bm - 0.5 * (b0 + b1)))
        widen = margin + 2.0 * move
        cl, ch = min(a0, am, a1) - widen, max(b0, bm, b1) + widen
        if ch - cl < 2.0 * math.pi:
            lo[j], hi[j] = cl, ch
    return lo, hi


def _knock_c(model: str) -> dict[str, str]:
    """:func:`catchplan.derive.c_code.knock_c`, as printed when the derivation was compiled
    (``catchplan/_generated/export_c.json``, proved fresh by a test), or printed now where
    that file lacks the model."""
    from .._generated import rendered

    got = (rendered("export_c.json") or {}).get(model)
    if got:
        return got
    from ..derive.c_code import knock_c

    return knock_c(model)


def _constants(p: Params) -> tuple[str, str]:
    """File-scope constants (``catchplan__<name>``) and their local aliases for the
    generated expressions: the ball's knock's, and the knocking finger's
    (:data:`catchplan.derive.c_code.HAND_C`, which the mobility models read)."""
    from ..ball import model_args
    from ..finger import _rotors, hand_args

    args = model_args(p)
    values = {a: float(args[a]) for a in GENERATED_ARGS if a not in ("q1", "D")}
    hand = hand_args(p)
    links, joints = _rotors(hand["rotor_inertia"], hand["rotor_armature"])
    values.update({n: hand[n] for n in ("link_radius", "housing_mass", "housing_inertia",
                                        "root_link_mass", "tip_link_mass")},
                  rotor_links=float(links), rotor_joints=float(joints))
    file_scope = "\n".join(f"static const double catchplan__{n} = {v!r};"
                            for n, v in values.items())
    local = "\n".join(f"    const double {n} = catchplan__{n}; (void){n};" for n in values)
    return file_scope, local


def _array(name: str, values, fmt=repr, ctype: str = "double") -> str:
    flat = [fmt(float(v)) if ctype == "double" else str(int(v)) for v in np.ravel(values)]
    rows = [", ".join(flat[i:i + 6]) for i in range(0, len(flat), 6)]
    return f"static const {ctype} {name}[{len(flat)}] = {{\n    " + ",\n    ".join(rows) + "\n};"


def c_header(p: Params, model: str, provenance: str = "") -> str:
    """The C99 header for parameter set ``p`` and ball impact model ``model`` (one derived
    in sympy: the C is printed from its expressions)."""
    can = exportable()
    if model not in can:
        raise CatchplanError(f"--model {model} cannot be exported: the C is printed for "
                             f"models with a closed or bounded-iteration form, which only "
                             f"{', '.join(can)} have")
    if inverse.reachable_D(p, model) is None:
        raise CatchplanError(f"under these parameters the finger reaches the ball at no D "
                             f"(model {model}): the header would answer unreachable "
                             f"everywhere; see `catchplan table`")
    t = run_table(p, model)
    f = p.finger
    n = max(int(math.ceil((f.q1_max - f.q1_min) / inverse.GRID_STEP)), 2) + 1
    consts, local = _constants(p)
    printed = _knock_c(model)
    subs = {
        "@PROVENANCE@": provenance,
        "@MODEL@": model,
        "@CONSTANTS@": consts,
        "@LOCALS@": local,
        "@HELPERS@": printed["helpers"].replace("@LOCALS@", local),
        "@KNOCK@": printed["knock"], "@ALPHA_D1@": printed["alpha_d1"],
        "@Q1MIN@": repr(f.q1_min), "@Q1MAX@": repr(f.q1_max), "@NGRID@": str(n),
        "@STACK@": str(8 * n),
        "@TD0@": repr(t.D0), "@TSTEP@": repr(t.step), "@TN@": str(t.count.size),
        "@TW@": str(t.width), "@TS@": str(t.samples),
        "@TCOUNT@": _array("catchplan__t_count", t.count, ctype="int"),
        "@TLO@": _array("catchplan__t_lo", t.lo), "@THI@": _array("catchplan__t_hi", t.hi),
        "@TALPHA@": _array("catchplan__t_alpha", np.nan_to_num(t.alpha, nan=1e300)),
        # each run's lowest and highest tabulated alpha (the fast path's range test)
        "@TAMIN@": _array("catchplan__t_amin", np.nan_to_num(t.alpha.min(axis=2), nan=1e300)),
        "@TAMAX@": _array("catchplan__t_amax", np.nan_to_num(t.alpha.max(axis=2), nan=1e300)),
        # NaN: the cell claims nothing (hi < lo is never true of NaN, so C reads it so)
        "@TRLO@": _array("catchplan__t_rlo", np.nan_to_num(t.reject_lo, nan=1.0)),
        "@TRHI@": _array("catchplan__t_rhi", np.nan_to_num(t.reject_hi, nan=-1.0)),
    }
    text = _TEMPLATE
    for k, v in subs.items():
        text = text.replace(k, v)
    return text


_TEMPLATE = (Path(__file__).with_name("export_template.h")).read_text()
