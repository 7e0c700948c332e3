"""``catchplan table``: design tables for the ball (q1d) and the cylinder (strikes)."""

from __future__ import annotations

import math

import click

from catchplan.models import BALL_MODELS, DEFAULT_BALL_MODEL

from .common import (InputError, envelope, format_option, format_rows, load_params, note, out,
                     param_options, parse_numbers)

from catchplan.cylinder import CYLINDER_MODELS, DEFAULT_CYLINDER_MODEL

CYLINDER_MODEL_NAMES = tuple(CYLINDER_MODELS.names())


@click.command("table", short_help="Design tables: q1d for the ball, the strikes for the cylinder.")
@click.option("--target", type=click.Choice(["ball", "cylinder"]), default="ball",
              show_default=True, help="What is caught.")
@click.option("--D", "d_text", default=None, metavar="CM",
              help="Ball: drop offset(s) D from the hand centre, in cm: 4, 2,4,6 or 2:8:2 "
                   "[default: 2,4,6,8].")
@click.option("--alpha", "alpha_text", default=None, metavar="DEG",
              help="Ball: wanted direction(s) alpha_d after the knock, in degrees (0: horizontal "
                   "toward the centre, + up): list or start:stop:step. Default -30:30:5, "
                   "clipped to what is reachable.")
@click.option("--theta", "theta_text", default=None, metavar="DEG",
              help="Cylinder: axis angle(s) in the horizontal plane, degrees in (-90, 90): list "
                   "or start:stop:step [default: 0:50:10, the paper's range].")
@click.option("--model", default=None,
              help=f"Impact model. Ball: {', '.join(BALL_MODELS.names())} [default "
                   f"{DEFAULT_BALL_MODEL}]. Cylinder: {', '.join(CYLINDER_MODEL_NAMES)} "
                   "[default coulomb]: the one the strategy uses; every model's omega is shown.")
@click.option("--sensitivity", is_flag=True,
              help="Ball: instead of the table, dq1d/dp for every parameter (derived), and the "
                   "q1 window and timing tolerance that keep U_alpha within +-delta.")
@click.option("--delta", "delta_deg", type=float, default=1.0, show_default=True,
              metavar="DEG", help="With --sensitivity: the U_alpha tolerance [deg].")
@format_option
@param_options
def command(target, d_text, alpha_text, theta_text, model, sensitivity, delta_deg, fmt,
            preset, config, sets):
    """Design tables.

    Ball (eq 13): the root angle q1d that sends the ball in direction alpha_d. Per row: D,
    alpha_d, q1d (the lowest root where several q1 give alpha_d; all are in q1d_all_deg),
    the contact angle theta (eq 10), the contact height above the root joint, the fingertip
    speed, the ball speed |u'|, the normal impulse, the ball's spin and whether the contact
    sticks (coulomb).

    Cylinder (eq 14-15): per axis angle theta, the contacts' distances a and b from G, the
    omega that turns the cylinder into the grasp (theta = 0) while it is in reach, the
    impulse and fingertip speed that give it, whether that speed is within the finger's,
    the time to align, and every model's omega for that strike and its moment arm.

    \b
    Examples:
      catchplan table --D 4
      catchplan table --D 4,6 --alpha 0 --model paper
      catchplan table --D 2:8:2 --alpha -10:10:5 --format json
      catchplan table --D 4 --sensitivity --delta 1
      catchplan table --target cylinder --theta 50
      catchplan table --target cylinder --theta 0:70:10 --set cylinder.mu=0.8
    """
    from catchplan import tables

    if target == "ball":
        if theta_text is not None:
            raise InputError("--theta is for --target cylinder; the ball takes --D and --alpha")
        model = model or DEFAULT_BALL_MODEL
        if model not in BALL_MODELS:
            raise InputError(f"--model {model!r} is not a ball model; choose from "
                             f"{', '.join(BALL_MODELS.names())}")
        Ds = [d / 100.0 for d in parse_numbers(d_text or "2,4,6,8", "--D", low=0.0, unit="cm")]
        alphas = None
        if alpha_text is not None:
            alphas = [math.radians(a) for a in parse_numbers(
                alpha_text, "--alpha", low=-180.0, high=180.0, low_open=True, unit="deg")]
        p = load_params(preset, config, sets)
        if sensitivity:
            _sensitivity(Ds, alphas, p, model, delta_deg, fmt)
            return
        t = tables.ball_table(Ds, alphas, p, model)
        columns = tables.BALL_COLUMNS
        header = f"model {model}, preset {p.preset}; q1d for each D and alpha_d"
        digits = {"D_cm": 2, "alpha_d_deg": 2, "q1d_deg": 3, "contact_angle_deg": 2,
                  "contact_height_mm": 1, "tip_speed_m_s": 3, "u_out_m_s": 3,
                  "impulse_N_s": 4, "spin_rad_s": 1}
    else:
        if sensitivity:
            raise InputError("--sensitivity is for --target ball")
        if d_text is not None or alpha_text is not None:
            raise InputError("--D and --alpha are for --target ball; the cylinder takes --theta")
        model = model or DEFAULT_CYLINDER_MODEL
        if model not in CYLINDER_MODEL_NAMES:
            raise InputError(f"--model {model!r} is not a cylinder model; choose from "
                             f"{', '.join(CYLINDER_MODEL_NAMES)}")
        thetas = None
        if theta_text is not None:
            thetas = [math.radians(x) for x in parse_numbers(
                theta_text, "--theta", low=-90.0, high=90.0, low_open=True, high_open=True,
                unit="deg")]
        p = load_params(preset, config, sets)
        t = tables.cylinder_table(thetas, p, model)
        columns = tables.cylinder_columns(CYLINDER_MODEL_NAMES)
        header = (f"model {model}, preset {p.preset}; cylinder strikes by F1 and F2 "
                  f"(omega toward theta = 0; arm = I omega / P per finger)")
        digits = {c: 1 for c in columns}
        digits.update({"impulse_N_s": 5, "tip_speed_m_s": 3, "tip_speed_max_m_s": 3})
    for n in t.notes:
        note(n)
    out(format_rows(t.rows, fmt, columns, header, doc=envelope(model, p, target=target),
                    digits=digits))


SENS_COLUMNS = ["D_cm", "alpha_d_deg", "q1d_deg", "key", "unit", "value", "dq1d_dp_deg",
                "one_sided", "window_deg", "window_ms"]


def _sensitivity(Ds, alphas, p, model, delta_deg, fmt) -> None:
    from catchplan import sensitivity as sens

    if not math.isfinite(delta_deg) or not 0.0 < delta_deg <= 45.0:
        raise InputError(f"--delta={delta_deg:g} is out of range; valid range (0, 45] deg")
    rows = []
    for D in Ds:
        for a in (alphas or [0.0]):
            s = sens.sensitivity(a, D, p, model, math.radians(delta_deg))
            w = math.degrees(s.window_width)
            for r in s.rows:
                rows.append({"D_cm": D * 100, "alpha_d_deg": math.degrees(a),
                             "q1d_deg": math.degrees(s.q1d), "key": r.key, "unit": r.unit,
                             "value": r.value, "dq1d_dp_deg": math.degrees(r.dq1d_dp),
                             "one_sided": r.one_sided, "window_deg": w,
                             "window_ms": s.window_width / p.finger.speed * 1000})
    header = (f"model {model}, preset {p.preset}; dq1d/dp in deg per unit of p (derived, "
              f"implicit eq 13); window: the q1 range keeping U_alpha within +-{delta_deg:g} deg, "
              f"and as time at finger.speed")
    out(format_rows(rows, fmt, SENS_COLUMNS, header, doc=envelope(model, p, target="ball",
                                                                   delta_deg=delta_deg),
                    digits={"dq1d_dp_deg": 4, "value": 4, "window_deg": 3, "window_ms": 3}))
