"""``catchplan sweep``: Monte Carlo sweeps of the ball or cylinder catch into a resumable
JSON Lines log."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .common import (InputError, InputPath, TargetCommand, Progress, at_option, axis_options,
                     axis_text, axis_values, conditions_option,
                     dumps_json, engine_option, format_option, format_rows, get_target,
                     load_params, measured_option, model_option, note, out, param_options,
                     parse_numbers, require_engine, target_option)


@click.command("sweep", cls=TargetCommand,
               short_help="Monte Carlo sweeps of the ball or cylinder catch, resumable, "
                                   "in parallel.")
@target_option
@axis_options("sweep")
@click.option("--vary", "vary_text", multiple=True, metavar="KEY=a:b:s",
              help="Also vary a parameter key (SI units, e.g. vision.noise_px=0:2:0.5), "
                   "q1d_offset or alpha_d (ball, degrees), strike_offset_ms or open_lean_deg "
                   "(cylinder, ms and degrees), or a control switch, 0 or 1: passive, whole_hand "
                   "or no_reach_edge (ball), plain, open_hand or carry (cylinder); "
                   "repeatable: every combination is a cell.")
@click.option("--trials", type=click.IntRange(1, 100000), default=10, show_default=True,
              help="Trials per cell.")
@click.option("--seed", type=click.IntRange(0, 2**31 - 1), default=0, show_default=True,
              help="Sweep seed; each trial's seed derives from it, its cell and its index.")
@click.option("--alpha", "alpha_deg", type=float, default=0.0, show_default=True,
              metavar="DEG", help="Wanted direction alpha_d after the knock, degrees.")
@model_option
@click.option("--vision", type=click.Choice(["render", "ideal"]), default="render",
              show_default=True, help="Rendered cameras, or the true pose (debugging).")
@engine_option
@click.option("--workers", type=click.IntRange(1, 256), default=1, show_default=True,
              help="Local worker processes, each with its own simulator.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Run on a Dask distributed cluster (e.g. tcp://host:8786) instead of "
                   "locally; needs the extra catchplan[dask]. Its workers must compute "
                   "with this process's numerics (docs/guide.md: start them with the pin "
                   "in their environment); a cluster whose workers do not is refused.")
@click.option("--strategy", "strategy_path", type=InputPath(), default=None,
              metavar="FILE.toml",
              help="A strategy file of `catchplan design`: each cell takes its choice at the "
                   "cell's D (alpha_d) or theta (strike or a plain close), as a cell quantity "
                   "of the log.")
@click.option("--out", "out_path", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.jsonl", help="The log: one finished trial per line; rerunning "
                                         "the same command resumes it.")
@click.option("--summary", "summary_path", type=InputPath(), default=None,
              metavar="FILE.jsonl", help="Print the cells of an existing log; run nothing.")
@click.option("--choose-alpha", is_flag=True,
              help="With --summary of a ball log that varies alpha_d: per D, the alpha_d "
                   "that catches surest with both grid neighbours (the lowest Wilson lower "
                   "bound of the three), ties broken by the widest q1 window for "
                   "U_alpha +-1 deg.")
@click.option("--compare", "compare_text", default=None, metavar="KEY=VALUE",
              help="With --summary of a log that varies KEY: the cells at KEY = VALUE are "
                   "the strategy, every other value of KEY a control; per control cell both "
                   "rates (over reachable trials), the difference and the two-sided p-value "
                   "of Fisher's exact test.")
@click.option("--against", "against_path", type=InputPath(), default=None,
              metavar="CONTROL.jsonl",
              help="With --summary: that log is the strategy, this one the control (another "
                   "--model, --alpha or set-up of the same target and grid); per shared cell "
                   "the same columns as --compare.")
@click.option("--model-errors", is_flag=True,
              help="With --summary: per cell, every model's error at the knock (strikes) "
                   "that happened in its trials: the mean and largest absolute error "
                   "(measured - model) and the trials within the target's tolerance (1 deg; "
                   "10 % of omega).")
@at_option("--model-errors")
@measured_option("--model-errors")
@format_option
@conditions_option
@param_options
def command(target, vary_text, trials, seed, alpha_deg, model, vision, engine, workers, scheduler,
            strategy_path, out_path, summary_path, choose_alpha, compare_text, against_path,
            model_errors, at_, measured, fmt, preset, config, sets, conditions, **axes):
    """Run a grid of seeded trials -- every D and every value of each --vary -- and stream
    each finished trial to the --out log (JSON Lines), flushed as it is written. Run the
    same command again to resume: what the log holds is skipped, a line torn by a kill is
    dropped, nothing is lost or run twice. On a terminal a progress bar on stderr shows
    the trials done and the time left (elsewhere one line at the end). Same seeds, same
    records, with any --workers.

    \b
    Examples:
      catchplan sweep --D 1:9:1 --trials 20 --out ball.jsonl --workers 2
      catchplan sweep --D 6 --vary vision.noise_px=0:2:0.5 --out noise.jsonl
      catchplan sweep --D 6 --vary q1d_offset=-10:10:2 --out offset.jsonl
      catchplan sweep --D 2:8:2 --out ball.jsonl --scheduler tcp://10.0.0.5:8786
      catchplan sweep --target cylinder --theta 0:70:10 --vary drop.scatter=0:0.01:0.005 --out cyl.jsonl
      catchplan sweep --summary ball.jsonl
      catchplan sweep --D 2:8:2 --vary alpha_d=-30:20:5 --out alpha.jsonl --workers 2
      catchplan sweep --summary alpha.jsonl --choose-alpha
      catchplan sweep --summary alpha.jsonl --compare alpha_d=-20
      catchplan sweep --summary coulomb.jsonl --against paper.jsonl
      catchplan sweep --summary alpha.jsonl --model-errors
      catchplan sweep --summary alpha.jsonl --model-errors --at finger
      catchplan sweep --summary alpha.jsonl --model-errors --at finger --measured knock
      catchplan sweep --D 2:8:1 --strategy ball.toml --vary drop.scatter=0:0.01:0.005 --out s.jsonl
      catchplan sweep --D 2:8:1 --strategy ball.toml --vary passive=0:1:1 --out s.jsonl
      catchplan sweep --summary s.jsonl --compare passive=0
      catchplan sweep --D 2:8:1 --vision ideal --engine mujoco --out mujoco.jsonl
    """
    readers = [name for name, given in (("--choose-alpha", choose_alpha),
                                         ("--compare", compare_text is not None),
                                         ("--against", against_path is not None),
                                         ("--model-errors", model_errors)) if given]
    if summary_path is not None:
        if len(readers) > 1:
            raise InputError(f"{' and '.join(readers)} exclude each other")
        if at_ != "contact" and not model_errors:
            raise InputError("--at is for --model-errors")
        if measured != "read" and not model_errors:
            raise InputError("--measured is for --model-errors")
        if model_errors:
            _model_errors(summary_path, fmt, at_, measured)
            return
        _summary(summary_path, choose_alpha, compare_text, against_path, fmt)
        return
    if readers:
        raise InputError(f"{readers[0]} reads a log: give it with --summary FILE.jsonl")
    if scheduler is not None and workers > 1:
        raise InputError("--workers and --scheduler exclude each other (the cluster has its own)")
    from catchplan.validation.targets import SIM_TARGETS

    tg = get_target(target)
    text = axis_text(tg, axes)
    model = tg.model(model)
    values = axis_values(tg, text, tg.axis.default)
    SIM_TARGETS.get(target).refuse_foreign({"alpha": alpha_deg}, SIM_TARGETS)
    if out_path is None:
        raise InputError("give --out FILE.jsonl for the log (or --summary FILE.jsonl to read one)")
    p = load_params(preset, config, sets, conditions)
    vary = _parse_vary(vary_text, p, target)
    per_value = _strategy_cells(strategy_path, tg, values, vary, p, model, alpha_deg)
    path = Path(out_path)
    if not path.parent.exists():
        raise InputError(f"--out {out_path!r}: folder {str(path.parent)!r} does not exist")
    require_engine(engine, vision, p)
    from catchplan.params import SPECS

    for key, vals in vary.items():  # every cell's parameters must be the engine's to simulate
        if key in SPECS:
            for v in vals:
                require_engine(engine, vision, p.replace({key: v}))
    _run(path, p, values, vary, trials, seed, math.radians(alpha_deg), model, vision, target,
         workers, scheduler, fmt, per_value, engine)


def _summary(summary_path: str, choose_alpha: bool, compare_text: str | None,
             against_path: str | None, fmt: str) -> None:
    from catchplan.validation import sweep

    compare = _parse_compare(compare_text) if compare_text is not None else None
    lines = _read_existing(summary_path, "--summary")
    if against_path is not None:
        _print_comparison(lines, sweep.compare_logs(lines, _read_existing(against_path,
                                                                          "--against")),
                          {"control_log": against_path}, fmt,
                          f"strategy {summary_path} against control {against_path} (paired: "
                          f"trials both ran with one seed; same_verdict, same_rest: of those, judged "
                          f"alike, before the hold test alike)")
        return
    if choose_alpha:
        _choose_alpha(lines, fmt)
        return
    if compare is not None:
        _compare(lines, *compare, fmt)
        return
    _print_cells(sweep.summarize(lines), fmt, lines)


def _run(path, p, values, vary, trials, seed, alpha_d, model, vision, target, workers,
         scheduler, fmt, per_value, engine: str) -> None:
    from catchplan.validation import sweep

    total = len(values) * math.prod(len(v) for v in vary.values()) * trials
    if total > sweep.MAX_TRIALS:
        raise InputError(f"the grid has {total} trials; at most {sweep.MAX_TRIALS} in one "
                         f"sweep (split it into several logs)")
    _check_cells(values, vary, target, per_value)
    with sweep.locked(path):
        log, _ = sweep.read_log(path)
        try:
            jobs = sweep.plan_jobs(p, values, vary, trials, seed, alpha_d, model, vision, log,
                                   target=target, per_value=per_value, engine=engine)
        except sweep.SweepError as exc:
            raise InputError(f"{path}: {exc}") from None
        total = len(sweep.cells(values, vary)) * trials
        if log:
            note(f"resuming {path}: {total - len(jobs)} of {total} trials done")
        progress = Progress(len(jobs))
        sweep.run(jobs, path, workers=workers, progress=progress, scheduler=scheduler)
        progress.finish()
        lines, _ = sweep.read_log(path)
    if per_value is None:
        _say_no_strategy(target, p.preset, vary, math.degrees(alpha_d))
    elif getattr(per_value, "conditions", ""):
        note(f"the strategy was {per_value.conditions}")
    _print_cells(sweep.summarize(lines), fmt, lines)


def _parse_vary(texts, p, target: str) -> dict:
    from catchplan.params import SPECS
    from catchplan.validation.targets import SIM_TARGETS

    special = {k: t.name for t in SIM_TARGETS for k in t.specials}
    vary = {}
    for text in texts:
        if "=" not in text:
            raise InputError(f"--vary {text!r}: not KEY=a:b:s")
        key, rng = (s.strip() for s in text.split("=", 1))
        if key not in SPECS and key not in special:
            raise InputError(f"--vary: unknown key {key!r}; a parameter key (see `catchplan "
                             f"params`) or one of {', '.join(special)}")
        if key in vary:
            raise InputError(f"--vary {key!r} given twice")
        if key in special and special[key] != target:
            raise InputError(f"--vary {key}: not a quantity of the {target} catch")
        values = parse_numbers(rng, f"--vary {key}")
        for v in values:
            if key in SPECS:
                SPECS[key].check(v)
            else:
                SIM_TARGETS.get(target).specials[key].check(v, f"--vary {key}")
        vary[key] = values
    return vary


def _say_no_strategy(target: str, preset: str, vary, alpha_deg: float) -> None:
    """Without --strategy the cells ran the default controls, where `validate` applies the
    preset's strategy: say so once the run is over (bad input stays one line), and how to
    apply it, unless the grid varies the quantity a strategy chooses."""
    from catchplan.io import checkout_root
    from catchplan.validation import strategy as st
    from catchplan.validation.targets import SIM_TARGETS

    key = SIM_TARGETS.get(target).strategy.key
    path = st.preset_strategy_path(preset, target)
    if key in vary or not path.is_file():
        return
    root = checkout_root()
    shown = Path(str(path))
    if root is not None and shown.is_relative_to(root):
        shown = shown.relative_to(root)
    what = f"knocked toward alpha_d = {alpha_deg:g} deg" if key == "alpha_d" else \
        f"ran the default {key} = 0"
    note(f"no --strategy: every cell {what}; validate applies the preset's strategy "
         f"(--strategy {shown})")


def _strategy_cells(path, tg, values, vary, p, model: str, alpha_deg: float):
    """The strategy's cell quantities per axis value (None without --strategy); refuses a
    strategy of another target or set-up, one without a choice at every value, and
    --alpha or a --vary of the quantity it chooses (a --vary that contradicts a choice,
    open_hand where it chose a plain close, is the target's check_cell's to refuse)."""
    if path is None:
        return None
    from catchplan.validation import strategy as st

    s = st.read(path)
    s.check_setup(tg.name, p, model)
    choices = {v: s.cell(s.require(v)) for v in values}
    own, _ = s.chooses(values)
    clash = [k for k in vary if k in own]
    if clash:
        raise InputError(f"--strategy chooses {', '.join(own)}; do not --vary {clash[0]} with it")
    if alpha_deg != 0.0 and "alpha_d" in own:
        raise InputError("--strategy chooses alpha_d at each D; do not give --alpha with it")
    return _Choices(choices, st.conditions_note(s, p.as_dict()))


class _Choices:
    """A strategy's cell quantities per axis value (called with the value), and the
    conditions it runs under where they are not its design's (``conditions``)."""

    def __init__(self, choices: dict, conditions: str) -> None:
        self._choices, self.conditions = choices, conditions

    def __call__(self, value):
        return self._choices[value]  # the cells' axis values are these values


def _check_cells(values, vary, target: str, per_value=None) -> None:
    """Refuse a grid with a contradictory cell (the target's rule), in one line."""
    from catchplan.errors import CatchplanError
    from catchplan.targets import TARGETS
    from catchplan.validation import sweep
    from catchplan.validation.targets import SIM_TARGETS

    check = SIM_TARGETS.get(target).check_cell
    key = TARGETS.get(target).axis.key
    for cell in sweep.cells(values, vary, key):
        if per_value is not None:
            cell = {**cell, **per_value(cell[key])}
        try:
            check(cell)
        except CatchplanError as exc:
            raise InputError(str(exc)) from None


def _log_envelope(lines) -> dict:
    """The JSON envelope of a log's summary: the model, preset, parameters and target of
    its set-up, and the versions that summarise it."""
    from catchplan.validation import sweep
    from catchplan.versions import versions

    setup = (lines[0].get("setup") or {}) if lines else {}
    return {"model": setup.get("model"), "preset": setup.get("preset"),
            "params": setup.get("params"), "versions": versions(),
            "target": sweep.line_target(lines[0]) if lines else None}


def _model_errors(summary_path: str, fmt: str, at_: str = "contact",
                  measured: str = "read") -> None:
    from catchplan.validation import sweep

    lines = _read_existing(summary_path, "--summary")
    rows = sweep.model_errors(lines, at_, measured)  # CatchplanError: one line, exit 2
    if fmt == "json":
        out(dumps_json({**_log_envelope(lines), "at": at_, "measured": measured,
                        "model_errors": rows}) + "\n")
        return
    cols = list(dict.fromkeys(k for r in rows for k in r))
    where = "contact that happened" if at_ == "contact" else "finger as it was"
    when = "" if measured == "read" else " (measured right after the knock)"
    out(format_rows(rows, fmt, cols, digits=_coordinate_digits(rows, lines),
                    header=f"every model's error at the {where}{when}, |measured - "
                           "model| (deg for U_alpha, % of the measured omega): per cell the "
                           "trials measured, each model's mean and largest |error| and the "
                           "trials within the tolerance"))


def _print_cells(rows, fmt, lines=()) -> None:
    if fmt == "json":
        out(dumps_json({**_log_envelope(lines), "cells": rows}) + "\n")
        return
    if not rows:
        out("# no finished trials\n")
        return
    # every row's columns: a design's candidates may set an extra the others do not
    cols = list(dict.fromkeys(k for r in rows for k in r))
    out(format_rows(rows, fmt, cols, digits=_coordinate_digits(rows, lines),
                    header="sweep cells: success rate with its 95 % Wilson interval, U_alpha "
                           "(omega) error against the prediction" + _fixed_alpha(lines)))


def _fixed_alpha(lines) -> str:
    """The alpha_d a ball log's cells knock toward where no cell chooses it (its set-up's)."""
    cell = lines[0].get("cell", {}) if lines else {}
    if "D_cm" not in cell or "alpha_d" in cell:
        return ""
    a = (lines[0].get("setup") or {}).get("alpha_d_deg")
    return "" if a is None else f"; every cell knocks toward alpha_d = {a:g} deg"


def _choose_alpha(lines, fmt) -> None:
    """The design's choice per axis value (:func:`catchplan.validation.design.choose`) from a
    log that varies the target's candidate (the ball's alpha_d)."""
    from catchplan import params as params_mod
    from catchplan.validation import design, sweep

    sim = sweep.sim_target(sweep.line_target(lines[0])) if lines else None
    if sim is None or not {sim.strategy.key, sim.core.axis.key} <= set(lines[0]["cell"]):
        raise InputError("--choose-alpha needs a log that varies its target's candidate "
                         "(a ball log that varies alpha_d: catchplan sweep --vary alpha_d=...)")
    key, axis = sim.strategy.key, sim.core.axis
    setup = lines[0]["setup"]
    p = params_mod.load(setup["preset"], overrides={k: float(v) for k, v in setup["params"].items()})
    rows = design.choose(sweep.summarize(lines), sim, p, setup["model"])
    if fmt == "json":
        out(dumps_json({**_log_envelope(lines), "choice": rows}) + "\n")
        return
    out(format_rows(rows, fmt, list(rows[0]),
                    header=f"{key} for robustness per {axis.name}: the highest score (lowest "
                           f"Wilson lower bound over it and its grid neighbours), ties by "
                           f"{sim.strategy.tiebreak_text}"))


def _parse_compare(text: str) -> tuple[str, float]:
    if "=" not in text:
        raise InputError(f"--compare {text!r}: not KEY=VALUE (e.g. alpha_d=-20)")
    key, value = (s.strip() for s in text.split("=", 1))
    if not key:
        raise InputError(f"--compare {text!r}: no key before '='")
    try:
        v = float(value)
    except ValueError:
        raise InputError(f"--compare {key}={value!r}: not a number") from None
    if not math.isfinite(v):
        raise InputError(f"--compare {key}={value!r}: not a finite number")
    return key, v


def _read_existing(path_text: str, flag: str) -> list[dict]:
    from catchplan.validation import sweep
    from catchplan.validation.sweep.jobs import grid_keys, same_setup, setup_difference

    path = Path(path_text)
    if not path.exists():
        raise InputError(f"{flag} {path_text!r} does not exist")
    lines = sweep.read_log(path)[0]
    first = lines[0].get("setup") if lines else None
    target = sweep.line_target(lines[0]) if lines else ""
    keys = grid_keys(lines[0]["cell"], target) if lines else []
    for n, ln in enumerate(lines[1:], 2):
        if grid_keys(ln["cell"], target) != keys:
            raise InputError(f"{flag} {path_text!r}: line {n} is a cell of another grid (it "
                             f"varies {', '.join(sorted(ln['cell']))}; line 1 varies "
                             f"{', '.join(keys)}); a log holds one sweep's trials, so "
                             f"summarize each sweep's log alone")
        # a log is one sweep's: these were put together (compared as the simulator reads
        # them, as a resume compares them)
        if first is None or not same_setup(ln.get("setup"), first):
            what = setup_difference(ln.get("setup"), first or {}, {}, here="on line 1")
            raise InputError(f"{flag} {path_text!r}: line {n} has another {what}; a log holds "
                             f"one sweep's trials, so summarize each sweep's log alone")
    return lines


def _compare(lines, key: str, value: float, fmt: str) -> None:
    from catchplan.validation import sweep

    _print_comparison(lines, sweep.compare(lines, key, value), {"strategy": {key: value}}, fmt,
                      f"strategy {key} = {value:g} against each other {key}")


def _print_comparison(lines, rows, extra: dict, fmt: str, what: str) -> None:
    if fmt == "json":
        out(dumps_json({**_log_envelope(lines), **extra, "comparisons": rows}) + "\n")
        return
    if not rows:
        out(f"# no control cells ({what})\n")
        return
    if fmt == "text":  # p-values span decades: two significant digits
        rows = [{**r, "fisher_p": "-" if math.isnan(r["fisher_p"]) else f"{r['fisher_p']:.2g}"}
                for r in rows]
    out(format_rows(rows, fmt, list(rows[0]), digits=_coordinate_digits(rows, lines),
                    header=f"{what}: caught of reachable trials, the rates, their difference "
                           f"and the two-sided Fisher exact p"))


def _coordinate_digits(rows, lines) -> dict[str, int]:
    """Decimals enough to tell a log's cell coordinates apart in a text table (2 to 6):
    drop.scatter = 0.0025 m must not print as 0.00."""
    digits = {}
    for k in (lines[0]["cell"] if lines else {}):
        values = [float(r[k]) for r in rows if isinstance(r.get(k), (int, float))]
        digits[k] = next((d for d in range(2, 7) if all(abs(round(v, d) - v) < 1e-12 * max(1, abs(v))
                                                         for v in values)), 6)
    return digits
