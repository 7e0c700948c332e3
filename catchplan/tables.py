"""Design tables: q1d for each (D, alpha_d), with what the knock does there.

Rows are flat dicts whose field names carry their unit (``D_cm``, ``q1d_deg``, ...), ready
for text, CSV or JSON. Unreachable requests are rows with ``reachable: False`` and a
``note``; :func:`ball_table` raises only when nothing requested is reachable.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from . import ball
from .models import BALL_MODELS
from .params import Params

BALL_COLUMNS = ("D_cm", "alpha_d_deg", "q1d_deg", "contact_angle_deg", "contact_height_mm",
                "tip_speed_m_s", "u_out_m_s", "impulse_N_s", "spin_rad_s", "stick",
                "n_roots", "q1d_all_deg", "reachable")

#: alpha_d [deg] a table shows when none are asked for, clipped to what is reachable.
DEFAULT_ALPHAS_DEG = tuple(range(-30, 31, 5))


@dataclass
class Table:
    rows: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def reachable(self) -> list[dict]:
        return [r for r in self.rows if r["reachable"]]


def ball_row(inv: ball.Inverse, p: Params, model: str) -> dict:
    """One table row for an inverse solution."""
    row = {"D_cm": round(inv.D * 100.0, 10), "alpha_d_deg": round(math.degrees(inv.alpha_d), 10)}
    if not inv.reachable:
        row.update({c: math.nan for c in BALL_COLUMNS if c not in row})
        row.update(n_roots=0, q1d_all_deg=[], reachable=False, stick=None)
        return row
    k = ball.knock(inv.q1d, inv.D, p, model)
    cx, cy = k.contact_point(p.finger.tip_radius)
    row.update(
        q1d_deg=math.degrees(inv.q1d),
        contact_angle_deg=math.degrees(float(k.theta)),
        contact_height_mm=float(cy) * 1000.0,
        tip_speed_m_s=float(k.tip_speed),
        u_out_m_s=float(k.u_out_speed),
        impulse_N_s=float(k.impulse_n),
        spin_rad_s=float(k.spin),
        stick=bool(k.stick) if BALL_MODELS.get(model).has_stick else None,
        n_roots=len(inv.roots),
        q1d_all_deg=[math.degrees(r) for r in inv.roots],
        reachable=True,
    )
    return row


def ball_table(Ds: Sequence[float], alphas: Sequence[float] | None, p: Params,
               model: str = "coulomb") -> Table:
    """q1d rows for every D [m] and alpha_d [rad].

    With ``alphas`` None the default range (:data:`DEFAULT_ALPHAS_DEG`) is used and
    clipped to what each D reaches, silently. Otherwise an unreachable D or alpha_d gives a
    row marked unreachable and a note; if nothing at all is reachable,
    :class:`catchplan.ball.Unreachable` says what is reachable.
    """
    explicit = alphas is not None
    alist = list(alphas) if explicit else [math.radians(a) for a in DEFAULT_ALPHAS_DEG]
    t = Table()
    first_error: str | None = None
    for D in Ds:
        try:
            ball.require_D(D, p, model)
        except ball.Unreachable as exc:
            first_error = first_error or str(exc)
            t.notes.append(str(exc))
            for a in alist if explicit else [math.nan]:
                t.rows.append(ball_row(ball.Inverse(D, a, math.nan, (), ()), p, model))
            continue
        for a in alist:
            inv = ball.q1d(a, D, p, model)
            if not inv.reachable:
                msg = (f"alpha_d={math.degrees(a):g} deg is unreachable at D={D * 100:g} cm "
                       f"(reachable: {ball.describe_ranges(inv.alpha_ranges)})")
                first_error = first_error or msg
                if not explicit:
                    continue
                t.notes.append(msg)
            t.rows.append(ball_row(inv, p, model))
    if not t.reachable:
        raise ball.Unreachable(first_error or "nothing requested is reachable")
    return t


# --- the cylinder ----------------------------------------------------------------------

#: theta [deg] a cylinder table shows when none are asked for: the paper's range.
DEFAULT_THETAS_DEG = tuple(range(0, 51, 10))


def cylinder_columns(models) -> tuple[str, ...]:
    return ("theta_deg", "a_mm", "b_mm", "omega_needed_rad_s", "time_in_reach_ms",
            "impulse_N_s", "tip_speed_m_s", "tip_speed_max_m_s", "time_to_align_ms",
            "feasible", *(f"omega_{m}_rad_s" for m in models), *(f"arm_{m}_mm" for m in models))


def cylinder_row(theta: float, p: Params, model: str) -> dict:
    """One row of the cylinder strategy at axis angle theta [rad]."""
    from . import cylinder

    pl = cylinder.plan(theta, p, model)
    I = p.cylinder.inertia
    row = {
        "theta_deg": round(math.degrees(theta), 10),
        "mirrored": theta < 0,
        "a_mm": pl.geometry.a * 1000, "b_mm": pl.geometry.b * 1000,
        "on_cylinder": pl.geometry.on_cylinder,
        "omega_needed_rad_s": pl.omega_needed,
        "time_in_reach_ms": pl.time_in_reach * 1000,
        "impulse_N_s": pl.impulse_needed,
        "tip_speed_m_s": pl.tip_speed_needed,
        "tip_speed_max_m_s": pl.tip_speed_max,
        "effective_mass_g": pl.effective_mass * 1000,
        "time_to_align_ms": pl.time_to_align * 1000,
        "feasible": pl.feasible,
    }
    for name in cylinder.CYLINDER_MODELS.names():
        row[f"omega_{name}_rad_s"] = pl.omega_at_plan[name]
    for name in cylinder.CYLINDER_MODELS.names():
        row[f"omega_per_impulse_{name}"] = pl.omega_per_impulse[name]
        row[f"arm_{name}_mm"] = I * pl.omega_per_impulse[name] * 1000 / 2.0
    return row


def cylinder_table(thetas: Sequence[float] | None, p: Params, model: str = "coulomb") -> Table:
    """The cylinder strategy for each theta [rad] (default: the paper's 0 to 50 deg).

    Rows whose contacts fall off the cylinder's side (|a| or |b| > L/2) are kept and
    marked (``on_cylinder`` False, ``feasible`` False), with a note.
    """
    t = Table()
    from .cylinder import Jammed

    for th in (thetas if thetas is not None else [math.radians(x) for x in DEFAULT_THETAS_DEG]):
        try:
            row = cylinder_row(th, p, model)
        except Jammed as exc:
            t.notes.append(str(exc))
            t.rows.append({"theta_deg": round(math.degrees(th), 10), "feasible": False, "reachable": False,
                           "jammed": True})
            continue
        row["reachable"] = row["on_cylinder"]
        if not row["on_cylinder"]:
            t.notes.append(f"theta={math.degrees(th):g} deg: the fingers' lines miss the "
                           f"cylinder's side (a = {row['a_mm']:.0f} mm > L/2 = "
                           f"{p.cylinder.length * 500:.0f} mm)")
        t.rows.append(row)
    return t
