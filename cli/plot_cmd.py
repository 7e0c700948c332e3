"""``catchplan plot``: figures (format from the file extension: png, svg, pdf)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import click

from catchplan.ball import BALL_MODELS, DEFAULT_BALL_MODEL

from .common import (InputPath, LiveChoice, Progress, load_params, load_referee_doc, note, param_options,
                     parse_numbers)
from .groups import OnceGroup


def _models(text: str) -> list[str]:
    """The ball models a figure shows: the listed ones in their order, or all: every
    registered one (the default last)."""
    if text != "all":
        return [n.strip() for n in text.split(",")]
    names = BALL_MODELS.names()
    return [n for n in names if n != DEFAULT_BALL_MODEL] + [DEFAULT_BALL_MODEL]


def _check_models(ctx, param, value: str) -> str:
    if value == "all":
        return value
    names = [n.strip() for n in value.split(",")]
    known = BALL_MODELS.names()
    for n in names:
        if n not in known:
            raise click.BadParameter(f"{n!r} is not a ball model; known: all, "
                                     f"{', '.join(known)}")
    if len(set(names)) != len(names):
        raise click.BadParameter(f"{value!r} names a model twice")
    return value


def _model_option(f):
    return click.option("--model", default="all", show_default=True, metavar="MODELS",
                        callback=_check_models,
                        help="Ball impact models side by side, comma-separated; all: every "
                             "registered one (`catchplan models`).")(f)


def _one_model_option(f):
    return click.option("--model", type=LiveChoice(BALL_MODELS.names), default=DEFAULT_BALL_MODEL,
                        show_default=True, help="Ball impact model.")(f)


def _output_option(default: str):
    return click.option("-o", "--output", default=default, show_default=True,
                        type=click.Path(dir_okay=False),
                        help="Figure file; png, svg or pdf by its extension.")


@click.group("plot", cls=OnceGroup, short_help="Draw a figure: alpha-q1 (Fig. 6), q1d-D, geometry (Fig. 5), "
                                "trajectory, success-map, sensitivity, omega-theta, omega-sim, referee.")
def command():
    """Draw a figure: alpha-q1 (Fig. 6), q1d-D, geometry (Fig. 5), trajectory (flight after
    the knock), success-map (a sweep log), sensitivity, omega-theta (cylinder), omega-sim
    (the cylinder's measured omega against every model's)."""


def _refuse_overwriting(inputs, output: str) -> None:
    """A figure must not be written over a file it is drawn from."""
    from pathlib import Path

    out = Path(output)
    for src in inputs:
        if out.exists() and src.exists() and out.resolve() == src.resolve():
            raise click.BadParameter(f"{output!r} is the file the figure is drawn from; give "
                                     f"another -o", param_hint="-o")


def _save(fig, path: str) -> None:
    from catchplan.outputs import plots

    plots.save(fig, path)
    note(f"wrote {path}")


def _drops_m(text: str, low_open: bool = False) -> list[float]:
    """--D values [cm] as metres (D >= 0, or > 0 with ``low_open``)."""
    return [d / 100 for d in parse_numbers(text, "--D", low=0.0, low_open=low_open, unit="cm")]


def _alphas_rad(text: str) -> list[float]:
    """--alpha values [deg] as radians, each in (-180, 180]."""
    return [math.radians(a) for a in parse_numbers(text, "--alpha", low=-180, high=180,
                                                   low_open=True, unit="deg")]


@command.command("alpha-q1", short_help="The paper's Fig. 6: U_alpha against q1 for each D.")
@click.option("--D", "d_text", default="2,4,6,8", show_default=True, metavar="CM",
              help="Drop offset(s) in cm.")
@click.option("--alpha", "alpha_deg", default=0.0, show_default=True, type=float,
              help="alpha_d [deg] whose q1d is marked.")
@_model_option
@click.option("--measured", "measured_doc", type=InputPath(), default=None, metavar="DOC",
              help="A ball `catchplan referee --format json` document: its knocks (q1 at the "
                   "contact, measured U_alpha) drawn as points on every panel.")
@click.option("--engine", "measured_engine", default=None, metavar="NAME",
              help="With --measured: the engine whose knocks are drawn  [default: the "
                   "document's first].")
@_output_option("fig6-alpha-q1.png")
@param_options
def alpha_q1(d_text, alpha_deg, model, measured_doc, measured_engine, output, preset, config,
             sets):
    """The paper's Fig. 6: U_alpha against q1 for each D, q1d at alpha_d marked; the
    simulator's knocks beside it with --measured.

    \b
    Example:
      catchplan plot alpha-q1 --D 2,4,6,8 --model paper,coulomb,routh \\
          --measured figures/referee-ball.json -o figures/fig6-alpha-q1.png
    """
    from catchplan.outputs import plots
    from catchplan.ball import curves

    Ds = _drops_m(d_text)
    (alpha,) = _alphas_rad(str(alpha_deg))
    p = load_params(preset, config, sets)
    knocks, label = _measured_knocks(measured_doc, measured_engine)
    if measured_doc:
        _refuse_overwriting([Path(measured_doc)], output)
    data = curves.alpha_curves(p, Ds, alpha, _models(model))
    _save(plots.fig_alpha_q1(data, knocks, label), output)


def _measured_knocks(name: str | None, engine: str | None) -> tuple[list, str]:
    """(D [m], q1 at the contact [deg], measured U_alpha [deg]) of a ball referee
    document's knocks in one engine, and their legend label."""
    if name is None:
        if engine is not None:
            raise click.BadParameter("--engine names whose knocks --measured draws; give "
                                     "--measured DOC", param_hint="--engine")
        return [], ""
    doc = load_referee_doc(name)
    if doc["target"] != "ball":
        raise click.BadParameter(f"{name!r} is a {doc['target']} referee document; Fig. 6 "
                                 f"draws the ball's knocks", param_hint="--measured")
    engine = engine or doc["engines"][0]
    if engine not in doc["engines"]:
        raise click.BadParameter(f"{name!r} has no engine {engine!r}; it has "
                                 f"{', '.join(doc['engines'])}", param_hint="--engine")
    knocks = [(r["D_cm"] / 100, r["q1_contact_deg"], r["alpha_meas_deg"])
              for r in doc["records"] if r["engine"] == engine
              and r.get("q1_contact_deg") is not None and r.get("alpha_meas_deg") is not None]
    return knocks, f"{engine}'s knock (referee: true state)"


@command.command("q1d-D")
@click.option("--D", "d_text", default="0:12:0.25", show_default=True, metavar="CM",
              help="D values [cm] along the axis.")
@click.option("--alpha", "alpha_text", default="-20,0,20", show_default=True, metavar="DEG",
              help="alpha_d [deg], one line each.")
@_model_option
@_output_option("q1d-D.png")
@param_options
def q1d_d(d_text, alpha_text, model, output, preset, config, sets):
    """q1d against D for chosen alpha_d.

    \b
    Example:
      catchplan plot q1d-D --alpha 0 -o q1d-D.svg
    """
    import numpy as np

    from catchplan.outputs import plots
    from catchplan.ball import curves

    Ds = np.array(_drops_m(d_text))
    alphas = _alphas_rad(alpha_text)
    p = load_params(preset, config, sets)
    _save(plots.fig_q1d_D(curves.q1d_curves(p, alphas, Ds, _models(model))), output)


@command.command("omega-theta", short_help="Cylinder: omega per unit impulse against theta, every model.")
@click.option("--theta", "theta_text", default="0:70:5", show_default=True, metavar="DEG",
              help="Axis angles [deg] along the axis, in (-90, 90).")
@click.option("--mu", "mu_text", default="0.2,0.5,1.0", show_default=True,
              help="Friction coefficients for the coulomb curves.")
@_output_option("omega-theta.png")
@param_options
def omega_theta(theta_text, mu_text, output, preset, config, sets):
    """omega per unit impulse against theta for the cylinder, under every model.

    \b
    Example:
      catchplan plot omega-theta -o figures/omega-theta.png
    """
    import numpy as np

    from catchplan.outputs import plots
    from catchplan.cylinder import curves

    th = np.radians(parse_numbers(theta_text, "--theta", low=-90, high=90, low_open=True,
                                  high_open=True, unit="deg"))
    mus = parse_numbers(mu_text, "--mu", low=0.0)
    p = load_params(preset, config, sets)
    _save(plots.fig_omega_theta(curves.omega_per_impulse(p, th, mus)), output)


@command.command("geometry", short_help="The paper's Fig. 5 for one knock, to scale.")
@click.option("--D", "d_cm", default=6.0, show_default=True, type=float, help="Drop offset [cm].")
@click.option("--q1", "q1_deg", default=None, type=float,
              help="Root angle at contact [deg]; default: q1d for alpha_d = 0 (coulomb).")
@_model_option
@_output_option("geometry.png")
@param_options
def geometry(d_cm, q1_deg, model, output, preset, config, sets):
    """The paper's Fig. 5 for one knock, to scale: finger, ball, normal, Sigma_C, u, v, u'.

    \b
    Example:
      catchplan plot geometry --D 6 --q1 -55 -o figures/geometry-D6.png
    """
    from catchplan import ball
    from catchplan.outputs import plots
    from catchplan.ball import curves

    D = parse_numbers(str(d_cm), "--D", low=0.0, unit="cm")[0] / 100
    p = load_params(preset, config, sets)
    if q1_deg is None:
        ball.require_D(D, p)
        inv = ball.q1d(0.0, D, p)
        if not inv.reachable:
            raise ball.Unreachable(f"alpha_d=0 is unreachable at D={D * 100:g} cm; give --q1")
        q1 = inv.q1d
    else:
        q1 = math.radians(parse_numbers(str(q1_deg), "--q1", low=-180, high=180, unit="deg")[0])
    _save(plots.fig_geometry(curves.knocks(p, D, q1, _models(model))), output)


@command.command("trajectory", short_help="Predicted flight after the knock against the far finger.")
@click.option("--D", "d_cm", default=6.0, show_default=True, type=float, help="Drop offset [cm].")
@click.option("--alpha", "alpha_text", default="-20,0,20", show_default=True, metavar="DEG",
              help="alpha_d values [deg] whose flights are drawn.")
@_one_model_option
@click.option("--simulator", is_flag=True,
              help="Use the simulated hand's fingertip radius (as `validate` does).")
@_output_option("trajectory.png")
@param_options
def trajectory(d_cm, alpha_text, model, simulator, output, preset, config, sets):
    """The predicted flight of the ball after the knock for each alpha_d, against the far
    finger: where it waits, what it can reach, and the closed posture of the catch (the
    postures `validate` uses), so a designer sees which alpha_d can be caught at all.

    \b
    Example:
      catchplan plot trajectory --D 6 --simulator -o figures/trajectory-D6.png
    """
    from catchplan import ball
    from catchplan.outputs import plots
    from catchplan.ball import curves
    from catchplan.validation.targets import ball_control as controller

    if not math.isfinite(d_cm) or d_cm <= 0:
        raise click.BadParameter(f"--D={d_cm:g} is out of range; valid range (0, inf) cm")
    alphas = _alphas_rad(alpha_text)
    p = load_params(preset, config, sets)
    if simulator:
        from catchplan import finger

        p = finger.simulated(p)
    D = d_cm / 100
    ball.require_D(D, p, model)
    w, c = controller.WAIT_POSTURE, controller.CLOSED_POSTURE
    _save(plots.fig_trajectory(curves.flights(p, D, alphas, model),
                               wait=(w["L_root"], w["L_tip"]), closed=(c["R_root"], c["R_tip"])),
          output)


@command.command("success-map", short_help="The catch rate of a sweep log as a heat map.")
@click.argument("log", type=InputPath())
@click.option("--y", "y_key", default=None, help="The varied key on the y axis [default: the "
                                                 "log's only varied key].")
@click.option("--panel", "panel_key", default=None,
              help="A further varied key: one map per value of it, side by side (e.g. "
                   "plain: the strategy beside its plain close).")
@_output_option("success-map.png")
def success_map(log, y_key, panel_key, output):
    """The catch rate of every cell of a `catchplan sweep` log: the target's axis (D for
    the ball, theta for the cylinder) across, the varied quantity up, each square with its
    rate and trial count (--panel: a map per value of a second varied key).

    \b
    Examples:
      catchplan plot success-map ball-noise.jsonl -o figures/success-map-noise.png
      catchplan plot success-map cyl.jsonl --y drop.axial --panel plain -o envelope.png
    """
    from pathlib import Path

    from catchplan.outputs import plots
    from catchplan.validation import sweep

    path = Path(log)
    if not path.exists():
        raise click.BadParameter(f"{log!r} does not exist", param_hint="LOG")
    _refuse_overwriting([path], output)
    lines, _ = sweep.read_log(path)
    if not lines:
        raise click.BadParameter(f"{log!r} holds no finished trials", param_hint="LOG")
    cells = sweep.summarize(lines)
    sim = sweep.sim_target(sweep.line_target(lines[0]))
    axis = sim.core.axis
    keys = [k for k in lines[0]["cell"] if k != axis.key]
    if panel_key is not None:
        _map_key(panel_key, [k for k in keys if k != y_key], axis, "--panel")
    y_key = _map_key(y_key, [k for k in keys if k != panel_key], axis, "--y")
    setup = lines[0].get("setup", {})
    default = setup.get("params", {}).get(y_key) if y_key else None
    default = default if isinstance(default, float) else None
    title = sim.map_title(setup, sum(c["trials"] for c in cells), keys, _fixed(lines, axis.key))
    label, scale = _axis_label(y_key, sim)
    if panel_key is None:
        _save(plots.fig_success_map(cells, axis, y_key, default, title, label, scale), output)
        return
    values = sorted({float(c[panel_key]) for c in cells})
    panels = [(f"{panel_key} = {v:g}", [c for c in cells if float(c[panel_key]) == v])
              for v in values]
    _save(plots.fig_success_maps(panels, axis, y_key, default, title, label, scale), output)


def _fixed(lines: list[dict], axis_key: str) -> dict[str, float]:
    """The cell keys of a log's ``lines`` (the target's axis aside) that hold one value in
    every line, with it; a key some lines lack is not fixed."""
    seen = [line["cell"] for line in lines]
    keys = {k for cell in seen for k in cell if k != axis_key}
    return {k: seen[0][k] for k in sorted(keys)
            if all(k in cell and cell[k] == seen[0][k] for cell in seen)}


def _map_key(key: str | None, keys: list[str], axis, option: str) -> str:
    """The varied key a success map's ``option`` names, of the log's ``keys`` (its only one
    where not named); BadParameter for one the log does not vary or a choice to make."""
    if key is None:
        if len(keys) > 1:
            raise click.BadParameter(f"the log varies {', '.join(keys)}; choose one with "
                                     f"{option}", param_hint=option)
        return keys[0] if keys else ""
    if key not in keys:
        raise click.BadParameter(f"{key!r} is not varied in the log (it varies "
                                 f"{', '.join(keys) or 'only ' + axis.name})", param_hint=option)
    return key


def _axis_label(key: str, sim) -> tuple[str, float]:
    """A varied quantity's axis label with its unit, and the factor to that unit (lengths
    in mm)."""
    from catchplan.params import SPECS

    if not key:
        return "", 1.0
    if key in SPECS:
        spec = SPECS[key]
        name = re.split(r"[;(]", spec.description)[0].strip().removeprefix("ball: ")
        unit, scale = ("mm", 1000.0) if spec.unit == "m" else (spec.unit, 1.0)
        return f"{name[:1].upper()}{name[1:]} [{unit}]", scale
    control = sim.specials.get(key)
    if control is None:
        return key, 1.0
    name = control.help.split(":")[0].split(".")[0].strip() if control.help else key
    return (f"{name} [{control.unit}]" if control.unit else name), 1.0


@command.command("omega-sim", short_help="Cylinder: simulated omega after the strikes against every model's.")
@click.argument("records", nargs=-1, required=True, type=InputPath())
@_output_option("omega-sim.png")
def omega_sim(records, output):
    """The cylinder's omega right after the strikes in the simulator against abs(theta), and
    every model's prediction for the same strikes, from `catchplan validate --target
    cylinder --format json` outputs or cylinder sweep logs (one or more files).

    \b
    Example:
      catchplan validate --target cylinder --theta 10:50:10 --trials 10 --format json > cyl.json
      catchplan plot omega-sim cyl.json -o figures/omega-sim.png
    """
    from catchplan.outputs import plots

    _refuse_overwriting([Path(r) for r in records], output)
    recs = []
    for name in records:
        recs += _trial_records(name)
    _save(plots.fig_omega_sim(recs), output)


@command.command("referee", short_help="Referee documents side by side: each model's error in "
                                       "both engines.")
@click.argument("docs", nargs=-1, required=True, type=InputPath())
@click.option("--model", default="coulomb", show_default=True,
              help="The model whose error is drawn.")
@click.option("--engine", "engine_names", default=None, metavar="NAMES",
              help="Comma-separated engines to draw  [default: every engine of each "
                   "document].")
@_output_option("referee.png")
def referee(docs, model, engine_names, output):
    """`catchplan referee --format json` outputs side by side, one panel each, titled by
    the parameters it changed: the error of --model at the contact that happened, in each
    engine (the ball's U_alpha against alpha_d per D, the cylinder's omega against theta).
    A document run at several touch phases (`referee --phases`) draws a mark per phase and
    the line through their mean.

    \b
    Example:
      catchplan referee --D 2:8:1 --alpha -30:20:10 --format json > r.json
      catchplan referee --D 2:8:1 --alpha -30:20:10 --set contact.mu=0 --format json > r0.json
      catchplan plot referee r.json r0.json -o figures/referee-ball.png
    """
    from catchplan.outputs import plots

    _refuse_overwriting([Path(d) for d in docs], output)
    loaded = [(plots.referee_label(doc), doc) for doc in map(load_referee_doc, docs)]
    if engine_names is not None:
        loaded = _only_engines(loaded, [e.strip() for e in engine_names.split(",")])
    targets = {d.get("target") for _, d in loaded}
    if len(targets) > 1:
        raise click.BadParameter("the documents are of different targets", param_hint="DOCS")
    from catchplan.validation import engines
    from catchplan.validation import referee as referee_mod

    layout = referee_mod.spec(str(targets.pop())).layout()
    _save(plots.fig_referee(loaded, layout, model, engines.styles()), output)


def _only_engines(loaded, names: list[str]) -> list:
    """The documents with only the named engines' records (each must have one)."""
    out = []
    for label, doc in loaded:
        keep = [e for e in doc["engines"] if e in names]
        if not keep:
            raise click.BadParameter(f"a document ({label}) has none of {', '.join(names)}; "
                                     f"it has {', '.join(doc['engines'])}",
                                     param_hint="--engine")
        out.append((label, {**doc, "engines": keep,
                            "records": [r for r in doc["records"] if r["engine"] in keep]}))
    return out


@command.command("tip-state", short_help="Ball: a model's error at the knocks against the "
                                        "tip joint's state.")
@click.argument("records", nargs=-1, required=True, type=InputPath())
@_one_model_option
@_output_option("tip-state.png")
def tip_state(records, model, output):
    """A ball model's error at the knocks that happened (measured U_alpha - model) against
    the tip joint's offset from 90 deg and its speed at the touching sub-step: at the
    design's finger (the tip at 90 deg at rest) and at the finger as it was, from ball sweep
    logs or `catchplan validate --format json` outputs.

    \b
    Example:
      catchplan plot tip-state figures/ball-knock.jsonl -o figures/tip-state.png
    """
    from catchplan.outputs import plots

    _refuse_overwriting([Path(r) for r in records], output)
    recs = []
    for name in records:
        recs += _trial_records(name)
    _save(plots.fig_tip_state(recs, model), output)


def _trial_records(name: str) -> list[dict]:
    """The trial records of a `validate --format json` document or a sweep log."""
    import json
    from pathlib import Path

    path = Path(name)
    if not path.exists():
        raise click.BadParameter(f"{name!r} does not exist", param_hint="RECORDS")
    try:
        doc = json.loads(path.read_text())
        recs = None
        if isinstance(doc, dict):
            recs = [doc["record"]] if "record" in doc else doc.get("records")
    except (json.JSONDecodeError, UnicodeDecodeError):
        from catchplan.validation import sweep

        lines, _ = sweep.read_log(path)
        recs = [ln["record"] for ln in lines]
    if not isinstance(recs, list) or not all(isinstance(r, dict) for r in recs):
        raise click.BadParameter(f"{name!r} holds no trial records (validate --format json "
                                 f"output or a sweep log)", param_hint="RECORDS")
    return recs


@command.command("sensitivity", short_help="How far q1d moves when a parameter is off.")
@click.option("--D", "d_text", default="2,4,6,8", show_default=True, metavar="CM",
              help="Drop offset(s) in cm.")
@click.option("--alpha", "alpha_deg", default=0.0, show_default=True, type=float,
              help="alpha_d [deg].")
@_one_model_option
@_output_option("sensitivity.png")
@param_options
def sensitivity_plot(d_text, alpha_deg, model, output, preset, config, sets):
    """The change of q1d, per D, that 1 mm of error in each length and 10 % of error in
    every other parameter cause (two panels), against the q1 window that keeps U_alpha
    within 1 deg (see `catchplan table --sensitivity`).

    \b
    Example:
      catchplan plot sensitivity --D 2,4,6,8 -o figures/sensitivity.png
    """
    from catchplan.outputs import plots
    from catchplan.ball import curves

    Ds = _drops_m(d_text, low_open=True)
    (alpha,) = _alphas_rad(str(alpha_deg))
    p = load_params(preset, config, sets)
    data = curves.sensitivities(p, Ds, alpha, model, progress=Progress(len(Ds), "D solved"))
    _save(plots.fig_sensitivity(data), output)
