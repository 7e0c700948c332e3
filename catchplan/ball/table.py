"""The ball's design table: q1d for each (D, alpha_d), with what the knock does there.

Rows are flat dicts whose field names carry their unit (``D_cm``, ``q1d_deg``, ...), ready
for text, CSV or JSON. Unreachable requests are rows with ``reachable: False`` and a
``note``; :func:`ball_table` raises only when nothing requested is reachable.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..params import Params
from ..tables import Table
from . import inverse
from .forward import knock
from .models import BALL_MODELS, DEFAULT_BALL_MODEL

BALL_COLUMNS = ("D_cm", "alpha_d_deg", "q1d_deg", "contact_angle_deg", "contact_height_mm",
                "tip_speed_m_s", "u_out_m_s", "impulse_N_s", "spin_rad_s", "stick",
                "n_roots", "q1d_all_deg", "reachable")

#: alpha_d [deg] a table shows when none are asked for, clipped to what is reachable.
DEFAULT_ALPHAS_DEG = tuple(range(-30, 31, 5))


def ball_rows(invs: Sequence[inverse.Inverse], p: Params, model: str) -> list[dict]:
    """The table rows of inverse solutions, the knock at every reported q1d evaluated in
    one call (elementwise: each row as alone)."""
    hit = [i for i, inv in enumerate(invs) if inv.reachable]
    k = knock(np.array([invs[i].q1d for i in hit]), np.array([invs[i].D for i in hit]), p,
              model) if hit else None
    at = {i: j for j, i in enumerate(hit)}
    has_stick = BALL_MODELS.get(model).has_stick
    rows = []
    for i, inv in enumerate(invs):
        row: dict[str, Any] = {"D_cm": round(inv.D * 100.0, 10),
                               "alpha_d_deg": round(math.degrees(inv.alpha_d), 10)}
        if not inv.reachable:
            row.update({c: math.nan for c in BALL_COLUMNS if c not in row})
            row.update(n_roots=0, q1d_all_deg=[], reachable=False, stick=None)
            rows.append(row)
            continue
        assert k is not None
        j = at[i]
        cx, cy = (v[j] for v in k.contact_point(p.finger.tip_radius))
        row.update(
            q1d_deg=math.degrees(inv.q1d),
            contact_angle_deg=math.degrees(float(k.theta[j])),
            contact_height_mm=float(cy) * 1000.0,
            tip_speed_m_s=float(k.tip_speed[j]),
            u_out_m_s=float(k.u_out_speed[j]),
            impulse_N_s=float(k.impulse_n[j]),
            spin_rad_s=float(k.spin[j]),
            stick=bool(k.stick[j]) if has_stick else None,
            n_roots=len(inv.roots),
            q1d_all_deg=[math.degrees(r) for r in inv.roots],
            reachable=True,
        )
        rows.append(row)
    return rows


def ball_table(Ds: Sequence[float], alphas: Sequence[float] | None, p: Params,
               model: str = DEFAULT_BALL_MODEL) -> Table:
    """q1d rows for every D [m] and alpha_d [rad].

    With ``alphas`` None the default range (:data:`DEFAULT_ALPHAS_DEG`) is used and
    clipped to what each D reaches, silently. Otherwise an unreachable D or alpha_d gives a
    row marked unreachable and a note; if nothing at all is reachable,
    :class:`catchplan.ball.Unreachable` says what is reachable. Every cell's q1d is solved
    in one call (:func:`.inverse.q1d_cells`).
    """
    explicit = alphas is not None
    alist = list(alphas) if alphas is not None else [math.radians(a) for a in DEFAULT_ALPHAS_DEG]
    t = Table()
    first_error: str | None = None
    # each D's answer: its note where the finger cannot reach it, else its cells
    plan: list[tuple[str | None, list[tuple[float, float]]]] = []
    for D in Ds:
        try:
            inverse.require_D(D, p, model)
        except inverse.Unreachable as exc:
            plan.append((str(exc), [(a, D) for a in (alist if explicit else [math.nan])]))
            continue
        plan.append((None, [(a, D) for a in alist]))
    solved = iter(inverse.q1d_cells([c for note, cs in plan if note is None for c in cs], p,
                                    model))
    invs = []
    for note, cs in plan:
        if note is not None:
            first_error = first_error or note
            t.notes.append(note)
            invs += [inverse.Inverse(D, a, math.nan, (), ()) for a, D in cs]
            continue
        for a, D in cs:
            inv = next(solved)
            if not inv.reachable:
                msg = (f"alpha_d={math.degrees(a):g} deg is unreachable at D={D * 100:g} cm "
                       f"(reachable: {inverse.describe_ranges(inv.alpha_ranges)})")
                first_error = first_error or msg
                if not explicit:
                    continue
                t.notes.append(msg)
            invs.append(inv)
    t.rows.extend(ball_rows(invs, p, model))
    if not t.reachable:
        raise inverse.Unreachable(first_error or "nothing requested is reachable")
    return t
