"""``catchplan table``: design tables for the ball (q1d) and the cylinder (strikes)."""

from __future__ import annotations

import math

import click

from .common import (InputError, TargetCommand, axis_options, axis_text, axis_values, envelope, format_option,
                     finger_text, format_rows, get_target, load_params, note, out, param_options,
                     parse_numbers, pick_columns, target_option)


@click.command("table", cls=TargetCommand,
               short_help="Design tables: q1d for the ball, the strikes for the cylinder.")
@target_option
@axis_options("table")
@click.option("--alpha", "alpha_text", default=None, metavar="DEG",
              help="Ball: wanted direction(s) alpha_d after the knock, in degrees (0: horizontal "
                   "toward the centre, + up): list or start:stop:step. Default -30:30:5, "
                   "clipped to what is reachable.")
@click.option("--model", default=None,
              help="Impact model of the target (`catchplan models` lists them) [default: the "
                   "target's]. Cylinder: the one the strategy uses; every model's omega is shown.")
@click.option("--sensitivity", is_flag=True,
              help="Ball: instead of the table, dq1d/dp for every parameter (derived), and the "
                   "q1 window and timing tolerance that keep U_alpha within +-delta.")
@click.option("--delta", "delta_deg", type=float, default=1.0, show_default=True,
              metavar="DEG", help="With --sensitivity: the U_alpha tolerance [deg].")
@click.option("--columns", "columns_text", default=None, metavar="NAMES",
              help="Text and CSV: these columns, in this order (comma-separated; any field of "
                   "the JSON rows) instead of the default ones.")
@format_option
@param_options
def command(target, alpha_text, model, sensitivity, delta_deg, columns_text, fmt, preset, config,
            sets, **axes):
    """Design tables.

    Ball (eq 13): the root angle q1d that sends the ball in direction alpha_d. Per row: D,
    alpha_d, q1d (the lowest root where several q1 give alpha_d; all are in q1d_all_deg),
    the contact angle theta (eq 10), the contact height above the root joint, the fingertip
    speed, the ball speed after the knock, the normal impulse, the ball's spin and whether the contact
    sticks (coulomb).

    Cylinder (eq 14-15): per axis angle theta, the contacts' distances a and b from G, the
    omega that turns the cylinder into the grasp (theta = 0) while it is in reach, the
    impulse and fingertip speed that give it, whether that speed is within the finger's,
    the time to align, the model's omega with the two strikes 1 us apart (omega_apart: a
    rigid strike is not continuous in the stagger at 0), and every model's omega for that
    strike and its moment arm.

    \b
    Examples:
      catchplan table --D 4
      catchplan table --D 4,6 --alpha 0 --model paper
      catchplan table --D 2:8:2 --alpha -10:10:5 --format json
      catchplan table --D 4 --sensitivity --delta 1
      catchplan table --target cylinder --theta 50
      catchplan table --target cylinder --theta 0:70:10 --set cylinder.mu=0.8
    """
    tg = get_target(target)
    text = axis_text(tg, axes)
    if alpha_text is not None and "alphas" not in tg.table_options:
        raise InputError(f"--alpha is for --target ball; the {tg.name} takes {tg.axis.flag}")
    if sensitivity and not tg.sensitivity:
        from catchplan.targets import TARGETS

        raise InputError(f"--sensitivity is for --target "
                         f"{' or '.join(t.name for t in TARGETS if t.sensitivity)}")
    if not sensitivity and click.get_current_context().get_parameter_source("delta_deg") \
            is not click.core.ParameterSource.DEFAULT:
        raise InputError("--delta is the U_alpha tolerance of --sensitivity; give both or "
                         "neither")
    model = tg.model(model)
    values = [tg.axis.to_si(v)
              for v in axis_values(tg, text, tg.axis.default, simulated=False)]
    options = {}
    if "alphas" in tg.table_options:
        options["alphas"] = None if alpha_text is None else [math.radians(a) for a in parse_numbers(
            alpha_text, "--alpha", low=-180.0, high=180.0, low_open=True, unit="deg")]
    p = load_params(preset, config, sets)
    if sensitivity:
        _sensitivity(tg.name, values, options["alphas"], p, model, delta_deg, fmt, columns_text)
        return
    t = tg.table(values, p, model, **options)
    for n in t.notes:
        note(n)
    columns = pick_columns(columns_text, tg.table_columns(tg.models.names()), t.rows)
    digits = {c: tg.table_digits.get(c, tg.table_default_digits) for c in columns}
    source = f", config {config}" if config else ""
    out(format_rows(t.rows, fmt, columns,
                    f"model {model}, preset {p.preset}{source}; {finger_text(p, model)}; "
                    f"{tg.table_header}",
                    doc=envelope(model, p, target=tg.name, config=config,
                                 finger=finger_text(p, model)), digits=digits))


SENS_COLUMNS = ["D_cm", "alpha_d_deg", "q1d_deg", "key", "unit", "value", "dq1d_dp_deg",
                "one_sided", "window_deg", "window_ms"]


def _sensitivity(target: str, Ds, alphas, p, model, delta_deg, fmt, columns_text=None) -> None:
    from catchplan.ball import sensitivity as sens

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
    header = (f"model {model}, preset {p.preset}; {finger_text(p, model)}; dq1d/dp in deg per unit of p "
              f"({sens.method(model)}, implicit eq 13); window: the q1 range keeping U_alpha "
              f"within +-{delta_deg:g} deg, and as time at finger.speed")
    columns = pick_columns(columns_text, SENS_COLUMNS, rows)
    out(format_rows(rows, fmt, columns, header, doc=envelope(model, p, target=target,
                                                                   delta_deg=delta_deg),
                    digits={"dq1d_dp_deg": 4, "value": 4, "window_deg": 3, "window_ms": 3}))
