"""``catchplan fit``: calibrate unpublished parameters to reference q1d values."""

from __future__ import annotations

import math

import click

from catchplan.ball import BALL_MODELS, DEFAULT_BALL_MODEL

from .common import (InputError, InputPath, LiveChoice, Progress, dumps_json, envelope, format_rows,
                     finger_text, load_params, note, out, param_options, parse_numbers,
                     refuse_clashes)


@click.command("fit", short_help="Fit unpublished parameters to reference q1d values.")
@click.option("--free", default="finger.base,contact.e", show_default=True, metavar="KEYS",
              help="Comma-separated parameter keys to fit.")
@click.option("--reference", type=InputPath(), default=None,
              help="CSV of your own points with columns D_cm, alpha_d_deg, q1d_deg. Default: the "
                   "paper's D=4 cm -> -37.4 deg and D=6 cm -> -54.7 deg at alpha_d=0.")
@click.option("--model", type=LiveChoice(BALL_MODELS.names), default="paper",
              show_default=True, help="Model the reference values were computed with.")
@click.option("--grid", default=None, metavar="KEY=START:STOP:STEP",
              help="Sweep an assumed parameter, refitting the free ones at each value, and "
                   "show how the --compare model's q1d moves.")
@click.option("--compare", type=LiveChoice(BALL_MODELS.names), default=DEFAULT_BALL_MODEL,
              show_default=True, help="With --grid: the model whose q1d the grid reports "
                                      "(the one a design would use).")
@click.option("--write", "write_path", type=click.Path(dir_okay=False), default=None,
              help="Save the fitted set as a TOML config (without --grid).")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True)
@param_options
def command(free, reference, model, grid, compare, write_path, fmt, preset, config, sets):
    """Fit parameters so that q1d reproduces reference points, by least squares.

    Two reference points fix two unknowns; the other unpublished values are assumptions,
    and --grid shows how far the prediction of --compare (the default model unless told)
    moves across equally good fits.

    \b
    Examples:
      catchplan fit
      catchplan fit --grid contact.mu=0.1:1.0:0.1
      catchplan fit --grid contact.mu=0.1:1.0:0.1 --compare routh
      catchplan fit --free finger.l1,contact.e --write my.toml
    """
    from catchplan.outputs import fit as F
    from catchplan import io, params as P

    keys = tuple(k.strip() for k in free.split(",") if k.strip())
    if not keys:
        raise InputError(f"--free {free!r} names no parameter; give keys like "
                         f"finger.base,contact.e")
    refuse_clashes({"--write": write_path}, {"--config": config, "--reference": reference})
    p = load_params(preset, config, sets)
    ref = F.read_reference(reference) if reference else list(F.PAPER_REFERENCE)
    under = _paper_finger(p) if reference is None else {}
    ref_rows = [{"D_cm": D * 100, "alpha_d_deg": math.degrees(a), "q1d_ref_deg": math.degrees(q)}
                for D, a, q in ref]
    if grid:
        _grid(grid, p, keys, ref, ref_rows, model, compare, fmt, under)
        if write_path:
            note("--write is ignored with --grid")
        return
    r = F.fit(p, keys, ref, model, under)
    rows = [{**rr, "q1d_fit_deg": rr["q1d_ref_deg"] + res, "residual_deg": res}
            for rr, res in zip(ref_rows, r.residuals_deg)]
    problems = r.implausible()
    if not r.success:
        note(f"the fit did not converge: {r.message}")
    for pr in problems:
        note(f"implausible: {pr}")
    if fmt == "json":
        out(dumps_json(envelope(model, r.params, free=list(keys), values=r.values, rows=rows,
                                fitted_under=under,
                                rms_residual_deg=r.rms_deg, converged=r.success,
                                implausible=problems)) + "\n")
    else:
        out(f"# fitted under model {model} (preset {p.preset}){_under_text(under)}; the fitted "
            f"set keeps its own {finger_text(r.params, DEFAULT_BALL_MODEL)}:\n")
        for k, v in r.values.items():
            out(f"{k} = {v:.6g} {P.SPECS[k].unit}\n")
        out(format_rows(rows, "text", list(rows[0]), digits={c: 3 for c in rows[0]}))
        out(f"# rms residual {r.rms_deg:.4f} deg\n")
    if write_path:
        io.write_text(write_path, P.to_toml(r.params))
        note(f"wrote {write_path}")


def _paper_finger(p) -> dict:
    """The paper's printed q1d are its point finger's: the values a fit to them evaluates
    the reference model under (:data:`catchplan.outputs.fit.PAPER_FINGER`), unless a config or
    ``--set`` chose the finger."""
    from catchplan.outputs import fit as F

    if any(p.sources[k].kind in ("set", "config") for k in F.PAPER_FINGER):
        return {}
    return dict(F.PAPER_FINGER)


def _under_text(under: dict) -> str:
    if not under:
        return ""
    return " with the paper's point finger (" + ", ".join(f"{k} = {v:g}" for k, v in under.items()) + ")"


def _grid(grid, p, keys, ref, ref_rows, model, compare, fmt, under) -> None:
    """Refit ``keys`` at each value of the grid's key; the spread of ``compare``'s q1d."""
    from catchplan.outputs import fit as F
    from catchplan import params as P

    gkey, sep, spec = grid.partition("=")
    gkey = gkey.strip()
    if not sep or gkey not in P.SPECS:
        raise InputError(f"--grid {grid!r}: use KEY=START:STOP:STEP with a key of `catchplan params`")
    values = parse_numbers(spec, f"--grid {gkey}")
    for v in values:
        P.SPECS[gkey].check(v)
    rows = []
    progress = Progress(len(values), "grid points refitted")
    for g in F.fit_grid(p, gkey, values, keys, ref, model, compare, progress=progress,
                        under=under):
        row = {gkey: g.value, **{k: g.result.values[k] for k in keys},
               "rms_residual_deg": g.result.rms_deg}
        for (D, _a, _), cq in zip(ref, g.compare_q1d_deg):
            row[f"{compare}_q1d_D{D * 100:g}_deg"] = cq
        rows.append(row)
    spread = {}
    for (D, _a, _) in ref:
        col = f"{compare}_q1d_D{D * 100:g}_deg"
        vals = [r[col] for r in rows if math.isfinite(r[col])]
        spread[col] = (max(vals) - min(vals)) if vals else math.nan
    if fmt == "json":
        out(dumps_json(envelope(model, p, reference=ref_rows, free=list(keys), grid=gkey,
                                fitted_under=under,
                                compare=compare, rows=rows,
                                **{f"{compare}_spread_deg": spread})) + "\n")
    else:
        cols = list(rows[0])
        out(format_rows(rows, "text", cols, header=f"refit {', '.join(keys)} under model "
                        f"{model}{_under_text(under)} for each {gkey}; {compare} on "
                        f"{finger_text(p, compare)}", digits={c: 4 for c in cols}))
        for col, s in spread.items():
            out(f"# spread of {col} across the grid: {s:.2f} deg\n")
