"""The cylinder's design table: per axis angle, the strike that turns it into the grasp."""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..params import Params
from ..tables import Table
from .contact import Jammed
from .models import CYLINDER_MODELS, DEFAULT_CYLINDER_MODEL
from .strategy import plan

#: theta [deg] a cylinder table shows when none are asked for: the paper's range.
DEFAULT_THETAS_DEG = tuple(range(0, 51, 10))


def cylinder_columns(models) -> tuple[str, ...]:
    return ("theta_deg", "a_mm", "b_mm", "omega_needed_rad_s", "time_in_reach_ms",
            "impulse_N_s", "tip_speed_m_s", "tip_speed_max_m_s", "time_to_align_ms",
            "feasible", "omega_top_rad_s", "omega_apart_rad_s",
            *(f"omega_{m}_rad_s" for m in models),
            *(f"arm_{m}_mm" for m in models))


def cylinder_row(theta: float, p: Params, model: str) -> dict:
    """One row of the cylinder strategy at axis angle theta [rad]."""
    pl = plan(theta, p, model)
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
        "omega_top_rad_s": pl.omega_top,
        "omega_apart_rad_s": pl.omega_apart,
    }
    for name in CYLINDER_MODELS.names():
        row[f"omega_{name}_rad_s"] = pl.omega_at_plan[name]
    for name in CYLINDER_MODELS.names():
        row[f"omega_per_impulse_{name}"] = pl.omega_per_impulse[name]
        row[f"arm_{name}_mm"] = I * pl.omega_per_impulse[name] * 1000 / 2.0
    return row


def cylinder_table(thetas: Sequence[float] | None, p: Params,
                   model: str = DEFAULT_CYLINDER_MODEL) -> Table:
    """The cylinder strategy for each theta [rad] (default: the paper's 0 to 50 deg).

    Rows whose contacts fall off the cylinder's side (``|a|`` or ``|b| > L/2``) are kept and
    marked (``on_cylinder`` False, ``feasible`` False), with a note.
    """
    t = Table()
    for th in (thetas if thetas is not None else [math.radians(x) for x in DEFAULT_THETAS_DEG]):
        try:
            row = cylinder_row(th, p, model)
        except Jammed as exc:
            t.notes.append(str(exc))
            t.rows.append({"theta_deg": round(math.degrees(th), 10), "feasible": False, "reachable": False,
                           "jammed": True})
            continue
        row["reachable"] = row["on_cylinder"]
        if row["on_cylinder"] and not row["feasible"]:
            t.notes.append(
                f"theta={math.degrees(th):g} deg: the strike needs {row['tip_speed_m_s']:.2f} "
                f"m/s of tip speed, above the finger's {row['tip_speed_max_m_s']:.2f} m/s; at "
                f"full speed it turns the cylinder at {row['omega_top_rad_s']:.1f} rad/s "
                f"(omega_top) of the {row['omega_needed_rad_s']:.1f} needed, and the grasp "
                f"must finish the turn (a strategy may still strike there: `catchplan "
                f"design`)")
        if not row["on_cylinder"]:
            t.notes.append(f"theta={math.degrees(th):g} deg: the fingers' lines miss the "
                           f"cylinder's side (a = {row['a_mm']:.0f} mm > L/2 = "
                           f"{p.cylinder.length * 500:.0f} mm)")
        t.rows.append(row)
    return t
