"""``catchplan design``: choose a strategy for a set-up in the simulator, confirm it on
new seeds, and write it as a strategy file."""

from __future__ import annotations

import dataclasses
import math
import shlex
from pathlib import Path

import click

from .common import (InputError, Progress, TargetCommand, axis_options, axis_text, axis_values,
                     dumps_json, format_option, format_rows, get_target, model_option, note,
                     out, param_options, parse_numbers, refuse_clashes, simulation_params,
                     target_option, conditions_option)

#: Trials a screening round unless told.
ROUND_TRIALS = 5


@click.command("design", cls=TargetCommand, targets=("design",),
               short_help="Choose a strategy in the simulator, confirm it, write it.")
@target_option
@axis_options("design")
@click.option("--screen-trials", type=click.IntRange(1, 1000), default=3, show_default=True,
              help="Screening trials per candidate and axis value (at most, with "
                   "--screening sequential).")
@click.option("--screening", type=click.Choice(["sequential", "fixed"]), default="sequential",
              show_default=True,
              help="sequential: in rounds of --round-trials, a candidate dropped once the "
                   "upper bound of its 95 % Wilson interval is below the best candidate's "
                   "lower bound; fixed: every candidate --screen-trials.")
@click.option("--round-trials", type=click.IntRange(1, 1000), default=ROUND_TRIALS,
              show_default=True,
              help="Trials a screening round (--screening sequential).")
@click.option("--trials", type=click.IntRange(1, 100000), default=10, show_default=True,
              help="Confirming trials per axis value, on seeds the screening did not use.")
@click.option("--seed", type=click.IntRange(0, 2**31 - 2), default=0, show_default=True,
              help="Design seed: the screening's trial seeds derive from it, the "
                   "confirmation's from it + 1.")
@model_option
@click.option("--vision", type=click.Choice(["render", "ideal"]), default="render",
              show_default=True, help="Rendered cameras, or the true pose (debugging).")
@click.option("--workers", type=click.IntRange(1, 256), default=1, show_default=True,
              help="Local worker processes.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Run on a Dask distributed cluster instead (the extra catchplan[dask]).")
@click.option("--out", "out_path", type=click.Path(dir_okay=False), required=True,
              metavar="FILE.toml", help="The strategy file to write.")
@click.option("--log-dir", type=click.Path(file_okay=False), default=None, metavar="DIR",
              help="Where the screening and confirming sweep logs go (FILE.screen.jsonl, "
                   "FILE.confirm.jsonl; default: beside --out). Rerunning resumes them.")
@format_option
@conditions_option
@param_options
def command(target, screen_trials, screening, round_trials, trials, seed, model, vision,
            workers, scheduler, out_path, log_dir, fmt, preset, config, sets, conditions,
            **given):
    """Choose, per D (ball) or theta (cylinder), what to do -- the alpha_d to knock toward;
    strike or a plain close -- by screening candidates in the simulator, then confirm each
    choice on seeds that did not choose it, and write the strategy file (TOML: the
    set-up, the seeds, the screening counts, the confirmed rates with their 95 % Wilson
    intervals, the versions). `catchplan validate --strategy FILE` and `catchplan sweep
    --strategy FILE` use it; the preset ships one per target, which validate uses unless
    a flag asks for something else.

    Ball candidates the finger cannot reach are screened out analytically (never
    simulated, never scored); of the rest the choice catches surest with its grid
    neighbours (the lowest Wilson lower bound of the three), ties by the widest analytic
    q1 window. Cylinder: the strike or a plain close (and, with --open-leans, plain
    closes whose open fingers wait at those leans), by the Wilson lower bound, the strike
    on a tie, then the plain close from the least lean.

    \b
    Examples:
      catchplan design --target ball --D 2:8:1 --trials 10 --seed 1 --out ball.toml --workers 2
      catchplan design --target cylinder --theta 0:50:10 --out cyl.toml --workers 2
      catchplan design --target cylinder --theta 50:70:10 --open-leans 60,75 --out wide.toml
      catchplan validate --D 3 --strategy ball.toml --trials 10
    """
    from catchplan.validation import design as design_mod
    from catchplan.validation import strategy as strategy_mod

    tg = get_target(target)
    model = tg.model(model)
    axes = {k: v for k, v in given.items() if k.startswith("axis_")}
    values = axis_values(tg, axis_text(tg, axes), tg.axis.default)
    own, candidates = _candidates(tg.name, given)
    path = Path(out_path)
    _check_paths(path, log_dir)
    screen_log, confirm_log = design_mod.logs(path, Path(log_dir) if log_dir else None)
    refuse_clashes({"--out": out_path, "the screening log": str(screen_log),
                    "the confirming log": str(confirm_log)}, {"--config": config})
    p = simulation_params(preset, config, sets, None, None, conditions)
    rounds = round_trials if screening == "sequential" else 0
    req = design_mod.DesignRequest(tg.name, tuple(values), tuple(candidates), screen_trials,
                                   trials, seed, model, vision, "", rounds)
    cmd = _command_line(tg, axis_text(tg, axes), own, req, path, log_dir, preset, config, sets,
                        conditions)
    req = dataclasses.replace(req, command=cmd)
    s = design_mod.design(p, req, path, Path(log_dir) if log_dir else None, workers,
                          scheduler, lambda what, n: Progress(n, f"{what} trials"), warn=note)
    strategy_mod.write(path, s)
    note(f"wrote {path}")
    _print(s, fmt)


def _candidates(target: str, given: dict) -> tuple[tuple[str, str] | None, list[dict]]:
    """The target's candidates as cell quantities (:meth:`design_candidates`): from its
    design option where given (the ball's ``--alphas``, the cylinder's ``--open-leans``:
    (flag, text) comes back for the command line) or its own fixed ones; another target's
    option given is refused."""
    from catchplan.validation.targets import SIM_TARGETS

    sim = SIM_TARGETS.get(target)
    schema = sim.strategy
    for other in SIM_TARGETS:
        o = other.strategy.option
        if o is not None and other.name != target and given.get(o.name) != o.unset \
                and (schema.option is None or schema.option.name != o.name):
            raise InputError(f"{o.flag} is for --target {other.name}")
    o = schema.option
    text = given.get(o.name) if o is not None else None
    if o is None or text is None:
        return None, sim.design_candidates(None)
    return (o.flag, text), sim.design_candidates(parse_numbers(text, o.flag, o.low, o.high))


def _check_paths(path: Path, log_dir: str | None) -> None:
    """Refuse, before the design runs, an --out that could not be written at its end."""
    import os

    if path.suffix != ".toml":
        raise InputError(f"--out {str(path)!r}: a strategy file ends in .toml")
    if not path.parent.exists():
        raise InputError(f"--out {str(path)!r}: folder {str(path.parent)!r} does not exist")
    if path.exists() and not path.resolve().is_file():  # a FIFO, a device, a link to one
        raise InputError(f"--out {str(path)!r} is not a regular file; a strategy file is "
                         f"written as one")
    if not os.access(path.parent, os.W_OK):
        raise InputError(f"--out {str(path)!r}: folder {str(path.parent)!r} is not writable")
    if log_dir is not None and not Path(log_dir).is_dir():
        raise InputError(f"--log-dir {log_dir!r} is not a folder")


def _command_line(tg, axis: str | None, own: tuple[str, str] | None, req, path: Path, log_dir,
                  preset, config, sets, conditions: str | None = None) -> str:
    """The design command that makes this file (for the file's first line); ``own`` the
    target's design option and its text, if it has one."""
    args = ["catchplan", "design", "--target", tg.name, tg.axis.flag,
            axis or tg.axis.default]
    if own is not None:
        args += list(own)
    args += ["--screen-trials", str(req.screen_trials)]
    if req.screening != "fixed":
        args += ["--round-trials", str(req.round_trials)]
    elif req.screen_trials > ROUND_TRIALS:  # the default rounds would not be one round
        args += ["--screening", "fixed"]
    args += ["--trials", str(req.trials), "--seed", str(req.seed), "--model", req.model,
             "--vision", req.vision]
    if preset != "namiki2004":
        args += ["--preset", preset]
    if config:
        args += ["--config", str(config)]
    if conditions:
        args += ["--conditions", conditions]
    for s in sets:
        args += ["--set", s]
    args += ["--out", str(path)]
    if log_dir is not None:
        args += ["--log-dir", str(log_dir)]
    return " ".join(shlex.quote(a) for a in args)


def _print(s, fmt: str) -> None:
    extras = s.sim.strategy.extras  # shown where a choice sets one, the default elsewhere
    shown = [k for k in extras if any(k in c.fields for c in s.choices)]
    rows = [{s.axis_key: c.value, **{k: c.fields[k] for k in s.sim.strategy.shown_fields},
             **{k: c.fields.get(k, extras[k].default) for k in shown},
             "caught": c.caught, "trials": c.trials, "rate": c.rate,
             "wilson95_low": c.wilson95_low, "wilson95_high": c.wilson95_high,
             "screened": " ".join(f"{k}:{v}" for k, v in c.screened.items())}
            for c in s.choices]
    if fmt == "json":
        out(dumps_json({"model": s.model, "preset": s.preset, "params": dict(s.params),
                        "versions": dict(s.versions), "target": s.target, "vision": s.vision,
                        "seed": s.seed, "command": s.command, "screening": s.screening,
                        "choices": rows}) + "\n")
        return
    out(format_rows(rows, fmt, list(rows[0]),
                    header=f"{s.target} strategy ({s.model}, vision {s.vision}, screening "
                           f"{s.screening}): the choice per {s.axis.name}, confirmed on "
                           f"{s.confirm_trials} new seeds each (95 % Wilson); screened "
                           f"candidate:caught/trials"))
    if any(math.isnan(c.rate) for c in s.choices):
        note("a choice has no reachable confirming trial")
