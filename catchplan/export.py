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

The knock's expressions, and U_alpha's derivative in q1, are the sympy derivation's
(:func:`catchplan.derive.ball.knock`, :func:`catchplan.derive.ball.sensitivity`), common
subexpressions eliminated, printed by ``sympy.printing.c``. The inverse has two ways:

* the full way follows :mod:`catchplan.ball.inverse` step by step -- the same 0.1 deg grid
  over the joint range, the runs of valid contact with their edges bisected, alpha
  unwrapped along each run, the brackets of alpha_d + 2 pi k, the lowest solved by a
  safeguarded Brent solver (at most ``CATCHPLAN_MAXITER`` iterations); about 0.2-0.3 ms;
* the fast way reads a table made at export time (:func:`run_table`: every run's alpha at
  48 root angles, every 0.5 mm of D): where the two tabulated D around the asked one each
  have exactly one root, in the same run, the root is bracketed near the interpolated one,
  the bracket checked at the asked D (valid ends, a true change of sign), and a
  safeguarded Newton step (bisection whenever the step leaves the bracket) finishes it;
  about 1.7 us (``benchmarks/bench_export.py``). Whatever it cannot settle -- several roots,
  a check that fails, an unreachable alpha_d -- goes the full way, so both give the root
  ``catchplan table`` reports (a test compares them to 1e-9 rad over a grid with
  unreachable cells and two-root cells).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pathlib import Path

from .ball import inverse
from .ball.models import GENERATED_ARGS
from .errors import CatchplanError
from .params import Params

#: The outputs of the knock the C code needs, in this order.
C_OUTPUTS = ("alpha", "radicand", "v_n", "u_n", "tip_x", "tip_y", "ball_y")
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


#: The model exported unless told: the nearest derived one to the default ``routh``, which
#: is solved numerically (W of the finger's chain, Routh's impulse space) and has no sympy
#: expression to print.
DEFAULT_EXPORT_MODEL = "coulomb"


def run_table(p: Params, model: str, step: float = TABLE_STEP, width: int = 3,
              samples: int = SAMPLES) -> RunTable:
    """The runs of valid contact over D from 0 to the finger's reach, ``step`` apart."""
    from .ball.forward import knock

    f = p.finger
    reach = f.base + f.l1 + f.l2 + p.ball.radius + f.tip_radius
    Ds = np.arange(0.0, reach + step, step)
    count = np.zeros(Ds.size, dtype=int)
    lo = np.zeros((Ds.size, width))
    hi = np.zeros((Ds.size, width))
    alpha = np.zeros((Ds.size, width, samples))
    for j, D in enumerate(Ds):
        brs = inverse.branches(float(D), p, model)
        count[j] = len(brs) if len(brs) <= width else width + 1
        for r, br in enumerate(brs[:width]):
            lo[j, r], hi[j, r] = br.q1[0], br.q1[-1]
            qs = np.linspace(br.q1[0], br.q1[-1], samples)
            a = knock(qs, float(D), p, model).alpha
            alpha[j, r] = np.unwrap(a) if np.all(np.isfinite(a)) else np.nan
    return RunTable(0.0, step, width, samples, count, lo, hi, alpha)


def _knock_c(model: str) -> tuple[str, str]:
    """The bodies of ``catchplan__knock`` (the knock's outputs :data:`C_OUTPUTS`) and
    ``catchplan__alpha_d1`` (the raw U_alpha and its derivative in q1, for Newton's steps),
    from q1, D and the constants."""
    import sympy as sp
    from sympy.printing.c import C99CodePrinter

    from .derive import ball as B

    exprs = B.knock(model)
    plain = {s: sp.Symbol(n) for s, n in zip(B.ARGS, B.ARG_NAMES)}
    pr = C99CodePrinter()

    def body(items: list) -> str:
        reps, reduced = sp.cse([sp.sympify(e).xreplace(plain) for e in items],
                               symbols=sp.numbered_symbols("x"))
        lines = [f"    const double {s} = {pr.doprint(e)};" for s, e in reps]
        return "\n".join(lines + [f"    out[{i}] = {pr.doprint(e)};" for i, e in enumerate(reduced)])

    derivative = B.sensitivity(model)["dalpha_dq1"]
    return body([exprs[k] for k in C_OUTPUTS]), body([exprs["alpha"], derivative])


def _constants(p: Params) -> tuple[str, str]:
    """File-scope constants (``catchplan__<name>``) and their local aliases for the
    generated expressions."""
    from .ball import model_args

    args = model_args(p)
    names = [a for a in GENERATED_ARGS if a not in ("q1", "D")]
    file_scope = "\n".join(f"static const double catchplan__{n} = {float(args[n])!r};"
                            for n in names)
    local = "\n".join(f"    const double {n} = catchplan__{n}; (void){n};" for n in names)
    return file_scope, local


def _array(name: str, values, fmt=repr, ctype: str = "double") -> str:
    flat = [fmt(float(v)) if ctype == "double" else str(int(v)) for v in np.ravel(values)]
    rows = [", ".join(flat[i:i + 6]) for i in range(0, len(flat), 6)]
    return f"static const {ctype} {name}[{len(flat)}] = {{\n    " + ",\n    ".join(rows) + "\n};"


def c_header(p: Params, model: str, provenance: str = "") -> str:
    """The C99 header for parameter set ``p`` and ball impact model ``model`` (one derived
    in sympy: the C is printed from its expressions)."""
    from .derive import ball as B

    if model not in B.IMPACTS:
        raise CatchplanError(f"--model {model} cannot be exported: the C is printed from a "
                             f"sympy derivation, which only {', '.join(B.IMPACTS)} have")
    t = run_table(p, model)
    f = p.finger
    n = max(int(math.ceil((f.q1_max - f.q1_min) / inverse.GRID_STEP)), 2) + 1
    consts, local = _constants(p)
    knock_c, alpha_d1 = _knock_c(model)
    subs = {
        "@PROVENANCE@": provenance,
        "@MODEL@": model,
        "@CONSTANTS@": consts,
        "@LOCALS@": local,
        "@KNOCK@": knock_c, "@ALPHA_D1@": alpha_d1,
        "@Q1MIN@": repr(f.q1_min), "@Q1MAX@": repr(f.q1_max), "@NGRID@": str(n),
        "@TD0@": repr(t.D0), "@TSTEP@": repr(t.step), "@TN@": str(t.count.size),
        "@TW@": str(t.width), "@TS@": str(t.samples),
        "@TCOUNT@": _array("catchplan__t_count", t.count, ctype="int"),
        "@TLO@": _array("catchplan__t_lo", t.lo), "@THI@": _array("catchplan__t_hi", t.hi),
        "@TALPHA@": _array("catchplan__t_alpha", np.nan_to_num(t.alpha, nan=1e300)),
    }
    text = _TEMPLATE
    for k, v in subs.items():
        text = text.replace(k, v)
    return text


_TEMPLATE = (Path(__file__).with_name("export_template.h")).read_text()
