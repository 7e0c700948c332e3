r"""The inverse of the knock, eq 13: the root angle q1d that sends the ball along alpha_d.

At one D, the root angles with a valid knock form runs (:class:`Branch`) over the joint
range; along each, U_alpha = f(q1, D) (eq 12) is continuous, and every crossing of
alpha_d (+ 2 pi k) is bracketed on a 0.1 deg grid and solved to 1e-14 rad by
:func:`chandrupatla` (the method of ``scipy.optimize.elementwise.find_root``, written out
here; vectorized: all brackets at once).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..errors import OutOfReach
from ..params import Params
from .forward import TWO_PI, knock, model_args, valid, wrap
from .models import BALL_MODELS, DEFAULT_BALL_MODEL, OUTPUTS


class Unreachable(OutOfReach):
    """A requested D or alpha_d that no root angle in the joint range gives."""


#: Grid step [rad] of the bracket search over the joint range.
GRID_STEP = math.radians(0.1)


@dataclass(frozen=True)
class Branch:
    r"""One run of root angles with valid contact at a fixed D, and U_alpha along it.

    The run's ends are refined to the edge of validity (to about 1e-12 rad).

    Parameters
    ----------
    q1 : numpy.ndarray
        Root angles along the run [rad], shape (k,), ascending.
    alpha : numpy.ndarray
        U_alpha at ``q1`` [rad], shape (k,), unwrapped along the run (continuous), so it
        may leave :math:`(-\pi, \pi]`.
    model_alpha : numpy.ndarray or None
        U_alpha at ``q1`` as the model gives it (:attr:`KnockState.model_alpha`): a
        bracket's ends need not be evaluated again when it is solved.
    """

    q1: np.ndarray
    alpha: np.ndarray
    #: U_alpha at ``q1`` as the model gives it (:attr:`KnockState.model_alpha`): a bracket's
    #: ends need not be evaluated again when it is solved.
    model_alpha: np.ndarray | None = None

    @property
    def alpha_range(self) -> tuple[float, float]:
        """The lowest and highest U_alpha on the run [rad], as (float, float)."""
        return float(np.min(self.alpha)), float(np.max(self.alpha))


def _edges(q_in, q_out, D, p: Params, model: str) -> np.ndarray:
    """Bisect validity edges, each between a valid (``q_in``) and an invalid (``q_out``)
    root angle at its ``D`` (a scalar, or an array like ``q_in``), all at once."""
    q_in = np.array(q_in, dtype=float)
    q_out = np.array(q_out, dtype=float)
    for _ in range(45):
        mid = 0.5 * (q_in + q_out)
        ok = valid(mid, D, p, model)
        q_in = np.where(ok, mid, q_in)
        q_out = np.where(ok, q_out, mid)
    return q_in


def branches(D: float, p: Params, model: str = DEFAULT_BALL_MODEL,
             step: float = GRID_STEP) -> list[Branch]:
    """The runs of valid contact over the joint range at one D.

    Parameters
    ----------
    D : float
        The drop offset [m].
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.
    step : float
        The grid step in q1 [rad] the validity is sampled at before its edges are bisected.

    Returns
    -------
    list of Branch
        Each run's q1 grid (shape (k,)) and U_alpha on it, ascending in q1. Computed once
        per (D, parameters, model, step): a table and a plot ask for the same D many times.
    """
    return list(branches_many([D], p, model, step)[0])


#: Branches already found, by (D, parameters, model, step, model object), oldest first.
_BRANCHES: OrderedDict[tuple, tuple[Branch, ...]] = OrderedDict()
#: How many D's branches :data:`_BRANCHES` keeps.
BRANCH_CACHE_SIZE = 4096


def branches_many(Ds, p: Params, model: str = DEFAULT_BALL_MODEL,
                  step: float = GRID_STEP) -> list[tuple[Branch, ...]]:
    """:func:`branches` at each of several D, those not yet known found together.

    One grid of validity over (q1, D), and every edge of every D bisected at once
    (elementwise, so each D's branches are the same as found alone).

    Parameters
    ----------
    Ds : sequence of float
        Drop offsets [m], shape (n,).
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.
    step : float
        The grid step in q1 [rad].

    Returns
    -------
    list of tuple of Branch
        One tuple per D, in the order of ``Ds``.
    """
    # the model object is in the key: a name registered anew is another model (held, so
    # that its id is not reused by a later one while the entry lives)
    impl = _Same(BALL_MODELS.get(model))
    keys = [(float(D), p, model, float(step), impl) for D in Ds]
    found = {k: _BRANCHES[k] for k in keys if k in _BRANCHES}
    missing = sorted({k[0] for k in keys if k not in found})
    if missing:
        for D, brs in zip(missing, _find_branches(np.array(missing), p, model, float(step))):
            found[(D, p, model, float(step), impl)] = brs
    for k in keys:
        _BRANCHES[k] = found[k]
        _BRANCHES.move_to_end(k)
    while len(_BRANCHES) > BRANCH_CACHE_SIZE:
        _BRANCHES.popitem(last=False)
    return [found[k] for k in keys]


class _Same:
    """A cache key part for an object, hashable or not: equal only to another for the same
    object (by identity), and holding it, so that its id stays its own."""

    __slots__ = ("obj",)

    def __init__(self, obj):
        self.obj = obj

    def __hash__(self) -> int:
        return id(self.obj)

    def __eq__(self, other) -> bool:
        return isinstance(other, _Same) and other.obj is self.obj


def _find_branches(Ds: np.ndarray, p: Params, model: str, step: float) -> list[tuple[Branch, ...]]:
    grids = _valid_runs(Ds, p, model, step)
    # U_alpha along every run of every D in one call (a costly model's impact solved once)
    alphas = _alpha_along(grids, Ds, p, model)
    out: list[list[Branch]] = [[] for _ in range(Ds.size)]
    for (j, qs), (a, raw) in zip(grids, alphas):
        keep = np.isfinite(a)
        if keep.sum() < 2:
            continue
        arrays = qs[keep], np.unwrap(a[keep]), raw[keep]
        for v in arrays:
            v.flags.writeable = False  # shared between callers
        out[j].append(Branch(*arrays))
    return [tuple(brs) for brs in out]


#: The runs of valid contact already found, by (contact function, D, parameters, step):
#: the models that share one (every registered model: ``knock_contact``) share their
#: validity grid and branch edges, to the bit.
_RUNS: OrderedDict[tuple, list[tuple[int, np.ndarray]]] = OrderedDict()
#: How many sets of runs :data:`_RUNS` keeps.
RUNS_CACHE_SIZE = 32


def _valid_runs(Ds: np.ndarray, p: Params, model: str, step: float) -> list[tuple[int, np.ndarray]]:
    """The runs of root angles with a valid contact at each of ``Ds``, as (D's index, the
    run's angles on the grid with its edges refined), remembered for the model's
    contact function (``contact_fn``; a model without one is not remembered)."""
    contact_fn = getattr(BALL_MODELS.get(model), "contact_fn", None)
    key = None if contact_fn is None else (contact_fn, tuple(Ds.tolist()), p, step)
    if key is not None and key in _RUNS:
        _RUNS.move_to_end(key)
        return _RUNS[key]
    grids = _find_runs(Ds, p, model, step)
    if key is not None:
        _RUNS[key] = grids
        while len(_RUNS) > RUNS_CACHE_SIZE:
            _RUNS.popitem(last=False)
    return grids


def _find_runs(Ds: np.ndarray, p: Params, model: str, step: float) -> list[tuple[int, np.ndarray]]:
    lo, hi = p.finger.q1_min, p.finger.q1_max
    n = max(int(math.ceil((hi - lo) / step)), 2) + 1
    q = np.linspace(lo, hi, n)
    # where the contact is valid: its geometry alone (a costly model's impact is solved
    # only on the runs, in _find_branches)
    ok = valid(q[:, None], Ds[None, :], p, model)
    runs = [_runs(np.flatnonzero(ok[:, j]), n) for j in range(Ds.size)]
    # every run's two edges, at every D, bisected together
    pairs = []  # (inside, outside, D)
    for j, (starts, ends) in enumerate(runs):
        pairs += [(q[s_], q[s_ - 1], Ds[j]) for s_ in starts[starts > 0]]
        pairs += [(q[e_], q[e_ + 1], Ds[j]) for e_ in ends[ends < n - 1]]
    q_in, q_out, at = (np.array(x) for x in zip(*pairs)) if pairs else ((), (), ())
    edges = iter(_edges(q_in, q_out, np.asarray(at), p, model)) if pairs else iter(())
    grids = []  # (D's index, the run's root angles), edges included
    for j, (starts, ends) in enumerate(runs):
        lo_edge = {s_: next(edges) for s_ in starts if s_ > 0}
        hi_edge = {e_: next(edges) for e_ in ends if e_ < n - 1}
        for s_, e_ in zip(starts, ends):
            run = list(q[s_:e_ + 1])
            if s_ > 0:
                run.insert(0, float(lo_edge[s_]))
            if e_ < n - 1:
                run.append(float(hi_edge[e_]))
            angles = np.array(run)
            angles.flags.writeable = False  # shared between models
            grids.append((j, angles))
    return grids


def _alpha_along(grids: list[tuple[int, np.ndarray]], Ds: np.ndarray, p: Params,
                 model: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """U_alpha along each run (the index of its D in ``Ds``, its root angles), wrapped and
    as the model gives it, all evaluated together (every model is elementwise: each value
    is the one found alone)."""
    if not grids:
        return []
    q_all = np.concatenate([qs for _, qs in grids])
    D_all = np.concatenate([np.full(qs.size, Ds[j]) for j, qs in grids])
    k = knock(q_all, D_all, p, model)
    cuts = np.cumsum([qs.size for _, qs in grids])[:-1]
    return list(zip(np.split(k.alpha, cuts), np.split(np.asarray(k.model_alpha, float), cuts)))


def _runs(idx: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The first and last indices of each run of consecutive grid indices ``idx``."""
    if idx.size == 0:
        return idx, idx
    splits = np.flatnonzero(np.diff(idx) > 1)
    return (np.concatenate(([idx[0]], idx[splits + 1])),
            np.concatenate((idx[splits], [idx[-1]])))


def _merge(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    merged: list[list[float]] = []
    for lo, hi in sorted(intervals):
        if merged and lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    return [(a, b) for a, b in merged]


def alpha_ranges(D: float, p: Params, model: str = DEFAULT_BALL_MODEL) -> list[tuple[float, float]]:
    """The reachable U_alpha at one D.

    Parameters
    ----------
    D : float
        The drop offset [m].
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.

    Returns
    -------
    list of (float, float)
        Merged intervals [rad], unwrapped (an interval may pass pi); empty where the finger
        cannot reach the ball at D.
    """
    return _merge([br.alpha_range for br in branches(D, p, model)])


def _targets(alpha_d: float, lo: float, hi: float) -> list[float]:
    """alpha_d + 2 pi k for every k that falls in [lo, hi]."""
    k0 = math.ceil((lo - alpha_d) / TWO_PI - 1e-12)
    k1 = math.floor((hi - alpha_d) / TWO_PI + 1e-12)
    return [alpha_d + TWO_PI * k for k in range(k0, k1 + 1)]


def brackets(alpha_d: float, D: float, p: Params, model: str = DEFAULT_BALL_MODEL,
             brs: list[Branch] | None = None) -> list[tuple[float, float]]:
    r"""Every grid interval of q1 in which :math:`f(q_1, D) - \alpha_d` changes sign.

    Parameters
    ----------
    alpha_d : float
        The wanted direction [rad].
    D : float
        The drop offset [m].
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.
    brs : list of Branch, optional
        The branches at D, if already known (default: :func:`branches`).

    Returns
    -------
    list of (float, float)
        The brackets (q_lo, q_hi) [rad], in q1 order; a grid point that is a root itself
        is a bracket of zero width.
    """
    return list(_brackets(alpha_d, brs if brs is not None else branches(D, p, model)))


def _brackets(alpha_d: float, brs) -> dict[tuple[float, float], tuple[float, float]]:
    """:func:`brackets` as keys, in q1 order, each with the model's U_alpha at its two ends
    (NaN where a branch does not hold it, and for a grid point that is a root itself: there
    :func:`solve` evaluates around it)."""
    out: dict[tuple[float, float], tuple[float, float]] = {}
    nan = math.nan
    for br in brs:
        lo, hi = br.alpha_range
        raw = br.model_alpha
        for target in _targets(alpha_d, lo, hi):
            g = br.alpha - target
            sgn = np.sign(g)
            for i in np.flatnonzero(sgn == 0):
                out[(br.q1[i], br.q1[i])] = (nan, nan)
            for i in np.flatnonzero(sgn[:-1] * sgn[1:] < 0):
                out.setdefault((br.q1[i], br.q1[i + 1]),
                               (nan, nan) if raw is None else (raw[i], raw[i + 1]))
    return dict(sorted(out.items()))


def chandrupatla(g, a, b, xtol: float = 1e-14, ftol: float = 1e-13, maxiter: int = 100,
                 fa=None, fb=None):
    """Vectorized bracketed root of ``g(x, idx)`` (Chandrupatla 1997), one per element.

    Inverse quadratic steps where safe, bisection otherwise; an element stops where its
    bracket is below ``xtol + 2 eps |x|`` or ``|g| < ftol``.

    Parameters
    ----------
    g : callable
        ``g(x, idx)`` evaluates the function at ``x`` for the elements ``idx``; only
        elements not yet converged are evaluated.
    a, b : numpy.ndarray
        The brackets, shape (n,): the signs of g differ at the two ends, or one is zero.
    xtol, ftol : float
        Tolerances on x and on g.
    maxiter : int
        The most iterations.
    fa, fb : numpy.ndarray, optional
        g at ``a`` and ``b`` where already known (NaN where not: those are evaluated).

    Returns
    -------
    numpy.ndarray
        The roots, shape (n,).
    """
    a = np.array(a, dtype=float, copy=True).ravel()
    b = np.array(b, dtype=float, copy=True).ravel()
    fa = _ends(g, a, fa)
    fb = _ends(g, b, fb)
    c, fc = a.copy(), fa.copy()
    x = np.where(np.abs(fa) < np.abs(fb), a, b)
    t = np.full(a.size, 0.5)
    act = np.ones(a.size, dtype=bool)
    eps = np.finfo(float).eps
    for _ in range(maxiter):
        i = np.flatnonzero(act)
        if i.size == 0:
            break
        ai, bi, fai, fbi, ti = a[i], b[i], fa[i], fb[i], t[i]
        xt = ai + ti * (bi - ai)
        ft = g(xt, i)
        same = np.sign(ft) == np.sign(fai)
        ci = np.where(same, ai, bi)
        fci = np.where(same, fai, fbi)
        bi = np.where(same, bi, ai)
        fbi = np.where(same, fbi, fai)
        ai, fai = xt, ft
        better = np.abs(fai) < np.abs(fbi)
        xm = np.where(better, ai, bi)
        fm = np.where(better, fai, fbi)
        tol = 2 * eps * np.abs(xm) + xtol
        with np.errstate(divide="ignore", invalid="ignore"):
            tlim = tol / np.abs(bi - ci)
            done = (np.abs(fm) < ftol) | (tlim > 0.5) | ~np.isfinite(tlim)
            xi = (ai - bi) / (ci - bi)
            phi = (fai - fbi) / (fci - fbi)
            iqi = (phi * phi < xi) & ((1 - phi) ** 2 < 1 - xi)
            tq = (fai / (fbi - fai) * fci / (fbi - fci)
                  + (ci - ai) / (bi - ai) * fai / (fci - fai) * fbi / (fci - fbi))
        tn = np.clip(np.where(iqi, tq, 0.5), tlim, 1 - tlim)
        a[i], b[i], c[i], fa[i], fb[i], fc[i], t[i], x[i] = ai, bi, ci, fai, fbi, fci, tn, xm
        act[i[done]] = False
    return x


def _ends(g, x: np.ndarray, known) -> np.ndarray:
    """g at the bracket ends ``x``: ``known`` where it is a number, evaluated elsewhere."""
    if known is None:
        return g(x, np.arange(x.size))
    f = np.array(known, dtype=float, copy=True).ravel()
    todo = np.flatnonzero(np.isnan(f))
    if todo.size:
        f[todo] = g(x[todo], todo)
    return f


def solve(alpha_d, D, q_lo, q_hi, p: Params, model: str = DEFAULT_BALL_MODEL,
          alpha_lo=None, alpha_hi=None, **arrays):
    r"""Vectorized root of :math:`f(q_1, D) = \alpha_d` inside brackets (Chandrupatla).

    Tolerances: 1e-14 rad on q1 and 1e-13 rad on alpha, so that f(solve(...)) equals
    alpha_d to well within 1e-9 rad.

    Parameters
    ----------
    alpha_d, D, q_lo, q_hi : array_like
        The wanted direction [rad], the drop offset [m] and each root's bracket [rad]; they
        broadcast.
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.
    alpha_lo, alpha_hi : array_like, optional
        The model's U_alpha at the brackets' ends where known (:attr:`Branch.model_alpha`
        at these parameters and ``arrays``; NaN where not), which are then not evaluated
        again.
    **arrays
        Per-element model arguments, as :func:`model_args` takes them.

    Returns
    -------
    numpy.ndarray
        q1 [rad], the broadcast shape.
    """
    alpha_d, D, q_lo, q_hi = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                                   for x in (alpha_d, D, q_lo, q_hi)))
    shape = alpha_d.shape
    args = model_args(p, **arrays)
    fn = BALL_MODELS.get(model).knock
    i_alpha = OUTPUTS.index("alpha")
    flat_a, flat_d = alpha_d.ravel(), D.ravel()
    vals = [np.asarray(v, dtype=float) for v in args.values()]
    per_elem = [np.broadcast_to(v, shape).ravel() if v.ndim else v for v in vals]

    def g(q, idx):
        pv = [v[idx] if np.ndim(v) else v for v in per_elem]
        with np.errstate(invalid="ignore", divide="ignore"):
            return wrap(fn(q, flat_d[idx], *pv)[i_alpha] - flat_a[idx])

    exact = (q_lo == q_hi).ravel()
    lo = np.where(exact, q_lo.ravel() - 1e-9, q_lo.ravel())
    hi = np.where(exact, q_hi.ravel() + 1e-9, q_hi.ravel())

    def known(alpha):  # g where the model's U_alpha is given, as g itself computes it
        if alpha is None:
            return None
        alpha = np.broadcast_to(np.asarray(alpha, dtype=float), shape).ravel()
        with np.errstate(invalid="ignore"):
            return np.where(exact, np.nan, wrap(alpha - flat_a))
    x = chandrupatla(g, lo, hi, fa=known(alpha_lo), fb=known(alpha_hi))
    return np.where(exact, q_lo.ravel(), x).reshape(shape)


@dataclass(frozen=True)
class Inverse:
    """q1d for one (D, alpha_d): the reported root, every root, and what is reachable.

    Parameters
    ----------
    D : float
        The drop offset [m].
    alpha_d : float
        The wanted direction [rad].
    q1d : float
        The lowest root [rad] (the finger leaning farthest out, the first the closing finger
        passes); NaN where unreachable.
    roots : tuple of float
        Every root in the joint range [rad], ascending.
    alpha_ranges : tuple of (float, float)
        The reachable U_alpha intervals at this D [rad].
    """

    D: float
    alpha_d: float
    q1d: float
    roots: tuple[float, ...]
    alpha_ranges: tuple[tuple[float, float], ...]

    @property
    def reachable(self) -> bool:
        """Whether some root angle gives alpha_d (bool)."""
        return bool(self.roots)


def q1d(alpha_d: float, D: float, p: Params, model: str = DEFAULT_BALL_MODEL) -> Inverse:
    r"""eq 13: the root angle(s) q1 with :math:`f(q_1, D) = \alpha_d`, within the joint range.

    Parameters
    ----------
    alpha_d : float
        The wanted direction U_alpha of the ball after the knock [rad] (0 horizontal toward
        the hand centre, positive up).
    D : float
        The drop offset from the hand centre toward the knocking finger [m].
    p : Params
        The parameter set (the finger's ``finger.*``, the ball's, the pair's ``contact.*``).
    model : str
        A registered ball impact model (:data:`catchplan.ball.BALL_MODELS`).

    Returns
    -------
    Inverse
        ``q1d`` the lowest root [rad] (NaN where unreachable), ``roots`` every root
        ascending, ``alpha_ranges`` the reachable U_alpha intervals at this D.

    Examples
    --------
    >>> import math
    >>> from catchplan import ball, params
    >>> round(math.degrees(ball.q1d(0.0, 0.04, params.load(), "paper").q1d), 1)
    -40.5
    """
    return q1d_cells([(alpha_d, D)], p, model)[0]


def q1d_cells(cells, p: Params, model: str = DEFAULT_BALL_MODEL) -> list[Inverse]:
    """:func:`q1d` for every cell at once.

    Parameters
    ----------
    cells : sequence of (float, float)
        (alpha_d [rad], D [m]) pairs, shape (n, 2).
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.

    Returns
    -------
    list of Inverse
        One per cell, in order. Every bracket of every cell is solved in one vectorized
        call; each root is the one the cell gives alone (the solve is elementwise).
    """
    cells = [(float(a), float(d)) for a, d in cells]
    distinct = sorted({d for _, d in cells})
    brs = dict(zip(distinct, branches_many(distinct, p, model)))
    per_cell = [_brackets(a, brs[d]) for a, d in cells]
    # every bracket of every cell: (alpha_d, D, q_lo, q_hi, U_alpha at q_lo, at q_hi)
    flat = [(a, d, lo, hi, f_lo, f_hi) for (a, d), bks in zip(cells, per_cell)
            for (lo, hi), (f_lo, f_hi) in bks.items()]
    found: Iterator[float] = iter(())
    if flat:
        A, D, lo, hi, f_lo, f_hi = (np.array(x, dtype=float) for x in zip(*flat))
        found = iter(solve(A, D, lo, hi, p, model, alpha_lo=f_lo, alpha_hi=f_hi).tolist())
    out = []
    for (a, d), bks in zip(cells, per_cell):
        ranges = tuple(_merge([br.alpha_range for br in brs[d]]))
        if not bks:
            out.append(Inverse(d, a, math.nan, (), ranges))
            continue
        cell = np.sort(np.array([next(found) for _ in bks]))
        roots = [float(cell[0])]
        for r in cell[1:]:
            if r - roots[-1] > 1e-11:  # one root found from two touching brackets
                roots.append(float(r))
        out.append(Inverse(d, a, roots[0], tuple(roots), ranges))
    return out


def q1d_many(alpha_d, D, p: Params, model: str = DEFAULT_BALL_MODEL) -> np.ndarray:
    """The reported q1d (:attr:`Inverse.q1d`) over arrays of alpha_d and D.

    Parameters
    ----------
    alpha_d, D : array_like
        Wanted directions [rad] and drop offsets [m]; they broadcast.
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.

    Returns
    -------
    numpy.ndarray
        q1d [rad], the broadcast shape; NaN where unreachable. Brackets are searched once
        per distinct D; the roots are then solved together.
    """
    alpha_d, D = np.broadcast_arrays(np.asarray(alpha_d, float), np.asarray(D, float))
    flat_a, flat_d = alpha_d.ravel(), D.ravel()
    lo, hi, a_lo, a_hi = (np.full(flat_a.shape, np.nan) for _ in range(4))
    distinct = sorted(set(flat_d.tolist()))
    cache = dict(zip(distinct, branches_many(distinct, p, model)))
    for i, (a, d) in enumerate(zip(flat_a, flat_d)):
        bks = _brackets(float(a), cache[float(d)])
        if bks:
            (lo[i], hi[i]), (a_lo[i], a_hi[i]) = next(iter(bks.items()))
    ok = np.isfinite(lo)
    out = np.full(flat_a.shape, np.nan)
    if ok.any():
        out[ok] = solve(flat_a[ok], flat_d[ok], lo[ok], hi[ok], p, model,
                        alpha_lo=a_lo[ok], alpha_hi=a_hi[ok])
    return out.reshape(alpha_d.shape)


def reachable_D(p: Params, model: str = DEFAULT_BALL_MODEL,
                step: float = 0.0005) -> tuple[float, float] | None:
    """The range of D at which the finger can knock the ball at all.

    Parameters
    ----------
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.
    step : float
        The resolution in D [m].

    Returns
    -------
    (float, float) or None
        The lowest and highest D >= 0 [m] at which some root angle in the joint range gives
        a valid knock, to ``step``; None if there is none.
    """
    reach = p.finger.base + p.finger.l1 + p.finger.l2 + p.ball.radius + p.finger.tip_radius
    Ds = np.arange(0.0, reach + step, step)
    q = np.linspace(p.finger.q1_min, p.finger.q1_max, 721)
    ok = knock(q[:, None], Ds[None, :], p, model).valid.any(axis=0)
    if not ok.any():
        return None
    return float(Ds[ok].min()), float(Ds[ok].max())


def require_D(D: float, p: Params, model: str = DEFAULT_BALL_MODEL) -> list[Branch]:
    """The branches at D (:func:`branches`), refusing a D the finger cannot reach.

    Parameters
    ----------
    D : float
        The drop offset [m].
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.

    Returns
    -------
    list of Branch
        As :func:`branches`, never empty.

    Raises
    ------
    Unreachable
        Where there is no branch, naming the reachable range of D (one line, for the
        command line).
    """
    brs = branches(D, p, model)
    if not brs:
        rng = reachable_D(p, model)
        where = ("nowhere" if rng is None else
                 f"{rng[0] * 100:.1f} to {rng[1] * 100:.1f} cm")
        raise Unreachable(f"D={D * 100:g} cm: the finger cannot knock the ball there "
                          f"(reachable D: {where})")
    return brs


def describe_ranges(ranges) -> str:
    """Reachable alpha intervals as text in degrees.

    Parameters
    ----------
    ranges : sequence of (float, float)
        Intervals [rad], as :func:`alpha_ranges` gives them.

    Returns
    -------
    str
        For example ``"[-40.2, 31.5] deg"``, intervals joined by commas.
    """
    return ", ".join(f"[{math.degrees(a):.1f}, {math.degrees(b):.1f}] deg" for a, b in ranges)
