"""``catchplan referee``: the knock or the strikes alone, in each engine, against every model."""

from __future__ import annotations

import math

import click

from .common import (InputError, InputPath, TargetCommand, Progress, at_option, axis_options,
                     axis_text, axis_values,
                     dumps_json, engine_names, envelope, finger_text, format_option,
                     format_rows,
                     get_target, load_params, load_referee_doc, model_option, out,
                     param_options, parse_numbers, referee_label, referees, require_engine,
                     target_option)


#: The referee's default alpha_d list [deg].
ALPHA_DEFAULT = "-20,0,20"
#: The columns of a model-error table (:func:`catchplan.validation.referee.model_errors`).
MODEL_ERROR_COLUMNS = ["engine", "model", "cases", "mean_err", "mean_abs_err", "max_abs_err",
                       "within", "closer", "sign_p"]


def _engines(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",")]
    known = engine_names()
    for n in names:
        if n not in known:
            raise InputError(f"--engine {n!r}: unknown engine; available: {', '.join(known)}")
    if len(set(names)) != len(names):
        raise InputError(f"--engine {text!r}: an engine is given twice")
    return names


@click.command("referee", cls=TargetCommand,
               short_help="The knock or the strikes alone, in each engine, against "
                                     "every model.")
@target_option
@axis_options("referee")
@click.option("--alpha", "alpha_text", default=ALPHA_DEFAULT, show_default=True, metavar="DEG",
              help="Ball: wanted directions alpha_d, degrees (a list or start:stop:step).")
@model_option
@click.option("--engine", "engine_text", default=",".join(referees()), show_default=True,
              metavar="NAMES", help="Engines to run each case in, comma-separated "
                                    f"({', '.join(engine_names())}).")
@click.option("--substeps", type=click.IntRange(1, 4096), default=None,
              help="Physics steps per 1 ms tick (the JSON document's \"substeps\").  "
                   "[default: each engine's]")
@click.option("--phases", type=click.IntRange(1, 64), default=1, show_default=True,
              help="Run each case this many times, the drop raised by k / N of what the "
                   "target falls in one physics step (k = 0 .. N-1), so that its touch "
                   "falls at N phases between two steps; the spread then holds each "
                   "engine's own variation over them (a row per case, engine and phase).")
@click.option("--summary", "summary_docs", multiple=True, type=InputPath(),
              metavar="DOC", help="Print every model's error per engine over the cases of "
                                  "this `referee --format json` document instead (repeat for "
                                  "several); run no case.")
@click.option("--cases", "per_case", is_flag=True,
              help="With --summary: print per case instead the engines' measured values, "
                   "their spread, each model's largest error over the engines and whether "
                   "it is within the spread (plus 0.5 deg for the ball, 5 % for the "
                   "cylinder), and per model how many cases are.")
@at_option("--summary")
@click.option("--calibration", is_flag=True,
              help="Print the calibrated contact pairs of each engine named that has "
                   "them (the drop, slide and sliding-impact tests) instead; run no case.")
@format_option
@param_options
def command(target, alpha_text, model, engine_text, substeps, phases, summary_docs, per_case, at_,
            calibration, fmt, preset, config, sets, **axes):
    """Run the knock (ball) or the two strikes (cylinder) alone in each engine: the true
    state, no vision noise, latency, lost frames or drop scatter; the finger driven to pass
    the planned q1d at the planned speed, as in a catch; stopped once the ball's direction
    (the cylinder's omega) after the contact is measured.

    Each row is one case in one engine: what it measured (alpha_meas_deg, omega_meas_rad_s)
    and every registered model's prediction at the contact that happened (the measured
    root angle and speed; the measured tip velocities, theta and fall speed), with each
    model's error (degrees; for the cylinder in % of the measured omega). A second table
    gives per case the engines' spread and every model's largest error -- a model's error
    means something only against the engines' disagreement.

    \b
    Examples:
      catchplan referee --D 2,4,6,8 --alpha -20,0,20
      catchplan referee --target cylinder --theta 10:50:10
      catchplan referee --D 6 --alpha 0 --set contact.mu=0 --set contact.duration=0.00025
      catchplan referee --D 2:8:1 --alpha -30:20:10 --format json
      catchplan referee --target cylinder --theta 10:50:10 --phases 4
      catchplan referee --calibration
      catchplan referee --summary figures/referee-ball.json
      catchplan referee --summary figures/referee-ball.json --cases
    """
    from catchplan.validation import referee

    if calibration:
        _calibration(load_params(preset, config, sets), fmt, engine_text)
        return
    if per_case and not summary_docs:
        raise InputError("--cases is for --summary DOC (a run prints its cases anyway)")
    if at_ != "contact" and not summary_docs:
        raise InputError("--at is for --summary DOC (a run prints the models at the contact)")
    if phases != 1 and summary_docs:
        raise InputError("--phases is for a run, not --summary DOC (a document holds its own)")
    if summary_docs:
        (_case_summaries if per_case else _summaries)(summary_docs, fmt, at_)
        return
    tg = get_target(target)
    rs = referee.spec(target)
    values = axis_values(tg, axis_text(tg, axes), tg.axis.default)
    model = tg.model(model)
    engines = _engines(engine_text)
    controls = _controls(target, rs, alpha_text)
    p = load_params(preset, config, sets)
    for e in engines:
        require_engine(e, "ideal", p)
    progress = Progress(len(values) * len(controls) * len(engines) * phases, "referee cases")
    rows = referee.run(p, target, [tg.axis.to_si(v) for v in values], engines, model, controls,
                       substeps=substeps, progress=progress, phases=phases)
    progress.finish()
    cases = referee.spread(rows, target)
    if fmt == "json":
        extra = {"phases": phases} if phases > 1 else {}
        out(dumps_json(envelope(model, p, target=target, engines=engines, substeps=substeps,
                                overrides=referee.OVERRIDES, **extra, records=rows,
                                cases=cases)) + "\n")
        return
    from catchplan.finger import simulated

    _print(rows, cases, target, model, engines, fmt, finger_text(simulated(p), model))


def _controls(target: str, rs, alpha_text: str) -> list[dict]:
    """The referee's varied control of ``target`` (``--alpha``: the ball's), a dict per
    value; a target that varies none takes the option only at its default."""
    from catchplan.validation.targets import SIM_TARGETS

    if rs.control is None or rs.control[0] != "alpha":
        if alpha_text != ALPHA_DEFAULT:
            owners = [t.name for t in SIM_TARGETS if t.referee and t.referee.control
                      and t.referee.control[0] == "alpha"]
            raise InputError(f"--alpha is for --target {' or '.join(owners)}")
        return [{}]
    c = next(c for c in SIM_TARGETS.get(target).controls if c.name == "alpha")
    alphas = parse_numbers(alpha_text, c.flag, low=c.low, high=c.high, low_open=c.low_open,
                           unit=c.unit)
    return [{"alpha": a} for a in alphas]


def _readable(row: dict) -> dict:
    """A model-error row for a text or CSV table: p to two figures, nothing against itself."""
    p = row["sign_p"]
    return {**row, "sign_p": "-" if p != p else f"{p:.2g}",
            "closer": "-" if p != p else row["closer"]}


def _rows(doc: dict, target: str, at_: str) -> list[dict]:
    """A document's rows with the errors ``at_`` (:data:`catchplan.validation.referee.AT`)."""
    from catchplan.validation import referee

    return referee.at(doc["records"], target, at_)


def _of_document(doc: dict) -> dict:
    """What a summary keeps of its document's envelope: the model, preset and parameters
    the cases ran with, and the versions that ran them."""
    return {k: doc.get(k) for k in ("model", "preset", "params", "versions")}


def _summary_envelope(results: list[dict]) -> dict:
    """The JSON of ``--summary``: the versions that summarized, then each document's."""
    from catchplan.versions import versions

    return {"versions": versions(), "summaries": results}


def _summaries(paths, fmt: str, at_: str = "contact") -> None:
    """Every model's error per engine in each referee document (``--summary``)."""
    from catchplan.validation import referee

    docs = [(path, load_referee_doc(path)) for path in paths]
    results = []
    where = "contact that happened" if at_ == "contact" else "finger as it was"
    for i, (path, doc) in enumerate(docs):
        target = str(doc.get("target"))
        rs = referee.spec(target)
        models = referee.model_errors(_rows(doc, target, at_), target)
        label = referee_label(doc)
        results.append({"document": str(path), **_of_document(doc), "target": target,
                        "substeps": doc.get("substeps"), "params_changed": label, "at": at_,
                        "models": models})
        if fmt != "json":
            out(("\n" if i else "") + format_rows(
                [_readable(m) for m in models], fmt, MODEL_ERROR_COLUMNS,
                header=f"{path} ({label}): every model's error at the {where}, "
                       f"measured - model [{rs.error_text}]; within: |error| <= "
                       f"{rs.tolerance:g}; closer: cases closer than the default model, of "
                       f"the untied; sign_p: the sign test's two-sided p"))
    if fmt == "json":
        out(dumps_json(_summary_envelope(results)) + "\n")


def _case_summaries(paths, fmt: str, at_: str = "contact") -> None:
    """Per case of each referee document, the engines against every model (``--cases``)."""
    from catchplan.validation import referee

    results = []
    for i, path in enumerate(paths):
        doc = load_referee_doc(path)
        target = str(doc.get("target"))
        cases = referee.spread(_rows(doc, target, at_), target)
        counts = referee.spread_counts(cases)
        results.append({"document": str(path), **_of_document(doc), "target": target,
                        "substeps": doc.get("substeps"), "params_changed": referee_label(doc),
                        "at": at_, "cases": cases,
                        "within_spread": {m: {"cases": n, "within": k}
                                          for m, (k, n) in counts.items()}})
        if fmt != "json":
            out(("\n" if i else "") + _case_table(cases, target, list(doc["engines"]), fmt,
                                                   f"{path} ({referee_label(doc)})"))
    if fmt == "json":
        out(dumps_json(_summary_envelope(results)) + "\n")


def _case_table(cases, target: str, engines, fmt: str, title: str) -> str:
    """The per-case table of :func:`catchplan.validation.referee.spread`, and its counts."""
    from catchplan.validation import referee

    rs = referee.spec(target)
    case_cols = list(rs.case)
    models = sorted({m for c in cases for m in c["worst_error"]})
    rows = []
    for c in cases:
        row = {k: c.get(k) for k in case_cols}
        row.update({e: _measured_text(c["measured"].get(e)) for e in engines})
        row["spread"] = c["spread"]
        for m in models:
            ok = c["within_spread"].get(m)
            row[m] = c["worst_error"].get(m, math.nan)
            row[f"{m}_in"] = "-" if ok is None else ("yes" if ok else "no")
        rows.append(row)
    counts = referee.spread_counts(cases)
    tally = ", ".join(f"{m} {k}/{n}" for m, (k, n) in counts.items())
    cols = [*case_cols, *engines, "spread", *(c for m in models for c in (m, f"{m}_in"))]
    return format_rows(rows, fmt, cols,
                       header=f"{title}: per case the engines' {rs.measured}, their spread "
                              f"[{rs.unit}], each model's largest |error| over the engines "
                              f"[{rs.unit}] and whether it is within the spread + "
                              f"{rs.spread_margin:g} {rs.unit} (model_in); within: {tally}")


def _measured_text(value):
    """An engine's measured value in a case table: the value, or for several phases
    their range as text ("lowest..highest")."""
    if not isinstance(value, list):
        return value
    got = [v for v in value if v is not None]
    return f"{min(got):.2f}..{max(got):.2f}" if got else None


def _calibration(p, fmt: str, engine_text: str) -> None:
    """Each named engine's contact calibration, where it has one (:attr:`.engines.Engine.
    calibration`)."""
    from catchplan.validation.engines import ENGINES

    engines = [ENGINES.get(n) for n in _engines(engine_text)]
    have = [e for e in engines if e.calibration is not None]
    if not have:
        raise InputError(f"--calibration: no engine of {engine_text!r} has a contact "
                         f"calibration (those that do: "
                         f"{', '.join(e.name for e in ENGINES if e.calibration) or 'none'})")
    from catchplan.validation.targets import SIM_TARGETS

    pairs = [(f"{t.name}-fingertip", t.body(p, (0.0, 0.0, 0.0))) for t in SIM_TARGETS]
    tables = []
    for e in have:
        require_engine(e.name, "ideal")
        assert e.calibration is not None
        tables.append(e.calibration(p, pairs))
    if fmt == "json":
        rows = [r for _, rs in tables for r in rs]
        out(dumps_json(envelope("", p, calibration=rows)) + "\n")
        return
    for header, rows in tables:
        cols = list(rows[0])
        out(format_rows(rows, fmt, cols, digits={c: 4 for c in cols}, header=header))


def _print(rows, cases, target: str, model: str, engines, fmt: str, finger: str = "") -> None:
    from catchplan.validation import referee

    rs = referee.spec(target)
    models = sorted({m for r in rows for m in r["error"]})
    case_cols = list(rs.case)
    flat = []
    for r in rows:
        row = {k: r.get(k) for k in ("engine", *case_cols)}
        if "phase" in r:
            row["phase"] = r["phase"]
        row[rs.measured] = r.get(rs.measured)
        for m in models:
            row[f"{m}_err"] = r["error"].get(m, math.nan)
        row.update({k: r.get(k) for k in rs.columns})
        row["note"] = "" if r.get("reachable", True) else "unreachable"
        if r.get(rs.measured) is None and r.get("reachable", True):
            row["note"] = r.get("reason", "")
        flat.append(row)
    phased = ["phase"] if any("phase" in r for r in rows) else []
    cols = ["engine", *case_cols, *phased, rs.measured, *(f"{m}_err" for m in models),
            *rs.columns, "note"]
    out(format_rows(flat, fmt, cols,
                    header=f"referee, {target}: the action alone (true state), planned by "
                           f"{model}; {finger}; error = measured - model [{rs.error_text}]"))
    if fmt != "text":
        return
    out("\n" + format_rows([_readable(m) for m in referee.model_errors(rows, target)], "text",
                           MODEL_ERROR_COLUMNS,
                           header=f"per engine and model over the cases [{rs.error_text}]; "
                                  f"within: |error| <= {rs.tolerance:g}; closer, sign_p: "
                                  f"against the default model on the same cases"))
    if rs.at_finger is not None and any(r.get("error_finger") for r in rows):
        at_finger = referee.at(rows, target, "finger")
        out("\n" + format_rows([_readable(m) for m in referee.model_errors(at_finger, target)],
                               "text", MODEL_ERROR_COLUMNS,
                               header=f"the same at the finger as it was (--at finger: the "
                                      f"models that take it) [{rs.error_text}]"))
    out("\n" + _case_table(cases, target, engines, "text", "the cases"))
