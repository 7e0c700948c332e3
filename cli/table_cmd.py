"""``catchplan table``: q1d design tables."""

from __future__ import annotations

import math

import click

from catchplan.models import BALL_MODELS, DEFAULT_BALL_MODEL

from .common import (envelope, format_option, format_rows, load_params, model_option, note, out,
                     param_options, parse_numbers)


@click.command("table")
@click.option("--D", "d_text", default="2,4,6,8", show_default=True, metavar="CM",
              help="Drop offset(s) D from the hand centre, in cm: 4, 2,4,6 or 2:8:2.")
@click.option("--alpha", "alpha_text", default=None, metavar="DEG",
              help="Wanted ball direction(s) alpha_d after the knock, in degrees (0: horizontal "
                   "toward the centre, + up): list or start:stop:step. Default -30:30:5, "
                   "clipped to what is reachable.")
@model_option(BALL_MODELS.names(), DEFAULT_BALL_MODEL, "Impact model that predicts the knock.")
@format_option
@param_options
def command(d_text, alpha_text, model, fmt, preset, config, sets):
    """Table of the root angle q1d that sends the ball in direction alpha_d (eq 13).

    Per row: D, alpha_d, q1d (the lowest root, where several q1 give alpha_d; all are in
    q1d_all_deg), the contact angle theta (eq 10), the contact height above the root
    joint, the fingertip speed, the ball speed |u'| after the knock, the normal impulse,
    the ball's spin and whether the contact sticks (coulomb).

    \b
    Examples:
      catchplan table --D 4
      catchplan table --D 4,6 --alpha 0 --model paper
      catchplan table --D 2:8:2 --alpha -10:10:5 --format json
    """
    from catchplan import tables

    Ds = [d / 100.0 for d in parse_numbers(d_text, "--D", low=0.0, unit="cm")]
    alphas = None
    if alpha_text is not None:
        alphas = [math.radians(a) for a in parse_numbers(
            alpha_text, "--alpha", low=-180.0, high=180.0, low_open=True, unit="deg")]
    p = load_params(preset, config, sets)
    t = tables.ball_table(Ds, alphas, p, model)
    for n in t.notes:
        note(n)
    header = f"model {model}, preset {p.preset}; q1d for each D and alpha_d"
    digits = {"D_cm": 2, "alpha_d_deg": 2, "q1d_deg": 3, "contact_angle_deg": 2,
              "contact_height_mm": 1, "tip_speed_m_s": 3, "u_out_m_s": 3, "impulse_N_s": 4,
              "spin_rad_s": 1}
    out(format_rows(t.rows, fmt, tables.BALL_COLUMNS, header,
                    doc=envelope(model, p, target="ball"), digits=digits))
