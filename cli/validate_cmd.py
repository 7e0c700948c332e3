"""``catchplan validate``: seeded catches in the simulator (pybullet or MuJoCo), judged by one rule."""

from __future__ import annotations

import dataclasses
import os
import sys
from pathlib import Path

import click

from catchplan.errors import CatchplanError

from .common import (InputError, InputPath, TargetCommand, axis_options, axis_text, axis_values,
                     conditions_option, declared_controls, dumps_json, engine_option,
                     envelope, finger_text,
                     format_option,
                     format_rows, frames_folder, get_target, model_option, note, out,
                     param_options, require_engine, simulation_params, target_option,
                     trial_progress)


@click.command("validate", cls=TargetCommand, targets=("controls",),
               short_help="Run seeded catches in the simulator and judge them.")
@target_option
@axis_options("validate")
@click.option("--strategy", "strategy_path", type=InputPath(), default=None,
              metavar="FILE.toml",
              help="A strategy file of `catchplan design`: its choice at each D (alpha_d) or "
                   "theta (strike or a plain close); an option it chooses (--alpha, --plain) "
                   "is refused with it.  [default: the preset's, unless --alpha, --model, a "
                   "control flag or other parameters are given]")
@model_option
@click.option("--trials", type=click.IntRange(1, 100000), default=1, show_default=True,
              help="Trials per D (theta).")
@click.option("--seed", type=click.IntRange(0, 2**31 - 1), default=0, show_default=True,
              help="Seed of the first trial; trial i uses seed + i.")
@click.option("--vision", type=click.Choice(["render", "ideal"]), default="render",
              show_default=True,
              help="render: the controller sees only the two cameras' images; ideal: the "
                   "true position (debugging, and comparing the engines).")
@click.option("--noise-px", type=float, default=None, metavar="PX",
              help="Centroid noise [px] (vision.noise_px).")
@click.option("--latency-ms", type=float, default=None, metavar="MS",
              help="Vision latency [ms] (vision.latency_ms).")
@engine_option
@click.option("--substeps", type=click.IntRange(1, 4096), default=None,
              help="Physics steps per 1 ms tick.  [default: the engine's: pybullet 16, "
                   "pybullet-fine 256, mujoco 16 and drake 32 in the shortest contact time "
                   "(contact.duration, cylinder.duration)]")
@click.option("--gui", is_flag=True, help="Watch in pybullet's GUI, 10x slower than real "
                                         "time (needs a display).")
@click.option("--frames", "frames_dir", type=click.Path(file_okay=False), default=None,
              metavar="DIR", help="Write a filmstrip PNG per trial (frames every 10 ms "
                                  "around the knock or strikes, from a third camera) into DIR.")
@click.option("--replay", "replay_path", type=InputPath(), default=None,
              metavar="FILE.jsonl", help="Re-run one trial of a `catchplan sweep` log exactly "
                                         "(with --line; combine with --gui or --frames). "
                                         "An --engine or --substeps given runs the same "
                                         "trial there instead (an experiment).")
@click.option("--line", "line_no", type=click.IntRange(1, None), default=None,
              help="With --replay: the log line (1 = first) to re-run.")
@format_option
@conditions_option
@param_options
def command(**opts):
    """Validate predicted catches in the simulator (pybullet, or MuJoCo with --engine).

    Ball: each trial drops the ball at offset D, renders both 128x128 cameras every 1 ms tick,
    segments and triangulates the ball, and lets the visual-feedback controller knock it at
    the predicted q1d (the chosen model, given the simulator's fingertip radius and the
    finger derived from the same hand.* parameters) toward the strategy's alpha_d; after the
    knock fingers R and L close (the middle finger stays parked). It rests when, in the
    0.1 s up to 0.5 s after the knock, the ball stays between the side fingers' bases above
    the palm, touches the hand, and moves less than 5 cm/s on average; it is caught when it
    then stays there, touched by two fingers, with the hand turned onto its side (the hold
    test: gravity turned through 90 deg over 0.3 s, then 0.2 s; records also say whether
    it was held upside down).

    Cylinder (--target cylinder --theta DEG): the 5 cm x 20 cm cylinder falls with its axis
    level at theta; vision measures its centre and axis from both images; the middle
    finger (F1) and a side finger (F2) strike it together at the speed the analytic plan
    asks for, and all three grasp (the other side finger, F3, waits open and catches the
    rotation as they close). Within 10 deg of the grasp orientation, and beyond the
    strikers' reach (60 deg), the hand closes plainly instead, as it does where the
    strategy says so. It rests when, in the 0.1 s up to 0.5 s after the strikes, it touches
    the middle finger and a side finger, stays above the palm, moves less than 5 cm/s and
    lies within 10 deg of the grasp orientation; caught when it also passes the hold test.

    Text output: a row per trial, then a row per D (theta) with the success rate and its
    95 % Wilson interval, and the mean error of the measured against the predicted U_alpha
    (omega).

    \b
    Examples:
      catchplan validate --D 3                 # the preset's strategy: alpha_d for D = 3 cm
      catchplan validate --D 3 --alpha 0       # the paper's alpha_d (a control)
      catchplan validate --D 2,4,6,8 --trials 10 --format json
      catchplan validate --D 3 --strategy ball.toml --trials 10
      catchplan validate --D 6 --q1d-offset 20 --trials 10   # a control that must fail
      catchplan validate --D 6 --passive --trials 10      # no knock
      catchplan validate --D 6 --frames figures/
      catchplan validate --target cylinder --theta 50
      catchplan validate --target cylinder --theta 0:50:10 --trials 10
      catchplan validate --target cylinder --theta 50 --plain --trials 10   # control
      catchplan validate --D 2:8:1 --trials 20 --engine mujoco
    """
    if opts["gui"]:  # the engine's GUI first, then the display it needs
        require_engine(opts["engine"], gui=True)
    _refuse_gui_without_display(opts["gui"])
    if opts["replay_path"] is not None or opts["line_no"] is not None:
        ctx = click.get_current_context()
        _refuse_with_replay(ctx)
        given = ctx.get_parameter_source("engine")
        engine = opts["engine"] if given is not click.core.ParameterSource.DEFAULT else None
        _replay(opts["replay_path"], opts["line_no"], opts["substeps"], opts["gui"],
                opts["frames_dir"], opts["fmt"], engine)
        return
    run = _Request(opts)
    cells = run.cells()
    if opts["frames_dir"] is not None:
        _write_frames(run, cells, Path(opts["frames_dir"]))
    _print(run, cells, opts["fmt"])


#: The options --replay takes beside --line: how to run the logged trial, not what it is.
REPLAY_OPTIONS = ("replay_path", "line_no", "engine", "substeps", "gui", "frames_dir", "fmt")


def _refuse_with_replay(ctx: click.Context) -> None:
    """A replay runs the logged trial as it was: an option that would say otherwise (its
    D, alpha_d, strategy, model, controls, parameters, seeds) is refused, not ignored."""
    for prm in ctx.command.params:
        if prm.name in REPLAY_OPTIONS or prm.name is None:
            continue
        if ctx.get_parameter_source(prm.name) not in (click.core.ParameterSource.DEFAULT,
                                                      None):
            flag = prm.opts[0] if prm.opts else prm.name
            raise InputError(f"{flag} does not go with --replay: the logged trial runs as it "
                             f"was (only --engine, --substeps, --gui, --frames and --format "
                             f"change how)")


def _refuse_gui_without_display(gui: bool) -> None:
    if gui and sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                         or os.environ.get("WAYLAND_DISPLAY")):
        # pybullet's GUI ends the whole process when it finds no X server
        raise InputError("--gui needs a display, and DISPLAY is not set")


class _Request:
    """A validate command's checked request: the target, its axis values, model, controls
    and parameters (every check happens before pybullet is imported)."""

    def __init__(self, opts: dict):
        from catchplan.validation.targets import SIM_TARGETS

        self.opts = opts
        self.target = get_target(opts["target"])
        self.sim = SIM_TARGETS.get(self.target.name)
        text = axis_text(self.target, opts)
        self.model = self.target.model(opts["model"])
        self.values = axis_values(self.target, text, self.target.axis.default)
        self.declared = declared_controls()
        self.controls = {c.name: opts[c.name] for c in self.declared}
        self.sim.refuse_foreign(self.controls, SIM_TARGETS)
        self.p = simulation_params(opts["preset"], opts["config"], opts["sets"],
                                   opts["noise_px"], opts["latency_ms"], opts["conditions"])
        require_engine(opts["engine"], opts["vision"], self.p,
                       film=opts["frames_dir"] is not None)
        self.notes: list[str] = []  # said once every check has passed (bad input: one line)
        self.strategy = self._strategy()
        for c in self.declared:  # an option whose unset value lets the strategy choose
            if self.controls[c.name] is None and c.option_default is None:
                self.controls[c.name] = c.default
        frames_folder(opts["frames_dir"])
        self.sim.check(self.controls, [self.target.axis.to_si(v) for v in self.values], self.p,
                       self.model)
        self._check_with_strategy()
        for line in self.notes:
            note(line)

    def cells(self):
        from catchplan.validation.run import run_cells

        o, sim = self.opts, self.sim

        def one(value, seed):
            trial = sim.trial(value, seed, self.model, o["vision"], self.controls_at(value))
            trial = dataclasses.replace(trial, engine=o["engine"])
            return sim.run(self.p, trial, substeps=o["substeps"], gui=o["gui"],
                           frames=o["frames_dir"] is not None)

        return run_cells([self.target.axis.to_si(v) for v in self.values], o["trials"],
                         o["seed"], one, progress=trial_progress)

    @property
    def what(self) -> str:
        return self.sim.variant(self.controls, self.model)

    def _strategy(self):
        """The strategy file given, or the preset's where nothing asks for another choice;
        None where none applies (with a note why, for the preset's)."""
        from catchplan.validation import strategy as st

        o, name = self.opts, self.target.name
        if o["strategy_path"] is not None:
            s = st.read(o["strategy_path"])
            s.check_setup(name, self.p, o["model"] and self.model)
            self._refuse_chosen(s)
            self.model = s.model  # the model it was designed with plans its choices
            if s.vision != o["vision"]:
                self.notes.append(f"{o['strategy_path']} was designed with vision {s.vision}; "
                                  f"it runs with vision {o['vision']} here")
            return s
        asked = o["model"] is not None or any(
            o[c.name] is not None if c.option_default is None else self.sim_control_given(c.name)
            for c in self.declared)
        if asked or not st.preset_strategies(o["preset"], name):
            return None
        found = st.preset_strategy_for(o["preset"], name, self.p.as_dict())
        if found is None:
            self.notes.append(f"no {name} strategy the preset ships is for these parameters; "
                              "none used")
            return None
        shipped, s = found
        if shipped != f"{o['preset']}-{name}.toml":
            self.notes.append(f"the preset's {name} strategy for these parameters: {shipped}")
        missing = [v for v in self.values if s.choice_at(v) is None]
        if missing:
            self.notes.append(f"the preset's {name} strategy has no choice at "
                              f"{', '.join(f'{v:g}' for v in missing)} {self.target.axis.unit} "
                              f"(it has {s.values_text()}): the default there")
        return s

    def _refuse_chosen(self, s) -> None:
        """Refuse, in one line, a control the strategy chooses at these values (it would
        override the option given): as ``sweep --strategy`` refuses a --vary of it."""
        cells, chosen = s.chooses(self.values)
        what = " and ".join(cells)
        for c in self.declared:
            given = (self.opts[c.name] is not None if c.option_default is None
                     else self.sim_control_given(c.name))
            if c.name in chosen and given:
                raise InputError(f"--strategy chooses {what} at each "
                                 f"{self.target.axis.flag.lstrip('-')}; do not give {c.flag} "
                                 f"with it")

    def _check_with_strategy(self) -> None:
        """The target's check of the controls each value runs with, the strategy's choice
        applied: an option that contradicts a choice (--carry where it closes plainly) is
        refused in one line naming the choice."""
        if self.strategy is None:
            return
        for v in self.values:
            v_si = self.target.axis.to_si(v)
            try:
                self.sim.check(self.controls_at(v_si), [v_si], self.p, self.model)
            except CatchplanError as exc:
                c = self.strategy.choice_at(v)
                raise InputError(f"the strategy chooses {self.strategy.describe(c)} at "
                                 f"{v:g} {self.target.axis.unit}: {exc}") from None

    def sim_control_given(self, key: str) -> bool:
        v = self.opts.get(key)
        return v not in (None, False, 0.0)

    def controls_at(self, value_si: float) -> dict:
        """The controls of a trial at axis value ``value_si``: the strategy's choice there."""
        if self.strategy is None:
            return self.controls
        c = self.strategy.choice_at(self.target.axis.from_si(value_si))
        return self.controls if c is None else {**self.controls, **self.strategy.controls(c)}


def _write_frames(run: _Request, cells, folder: Path) -> None:
    from catchplan.validation.filmstrip import save_filmstrip

    o = run.opts
    caption = (f"engine {o['engine']}, vision {o['vision']}, model {run.model}; frames every "
               f"10 ms from the planned contact; fingers named at their root joints")
    for c in cells:
        for r in c.records:
            if r.frames:
                path = folder / run.sim.frame_name(r)
                save_filmstrip(r.frames, path, run.sim.frame_title(r, run.what), r.frame_event,
                               _film_marks(run.sim, run.p, r), caption)
                note(f"wrote {path}")


def _film_marks(sim, p, record) -> list:
    """Per film camera, where the target's finger labels go."""
    from catchplan.validation import vision
    from catchplan.validation.filmstrip import finger_marks

    cams = (vision.film_camera(), vision.film_top_camera())
    return finger_marks(cams, p, sim.film_labels(record))


def _print(run: _Request, cells, fmt: str) -> None:
    from catchplan.validation.run import overall

    sim, o = run.sim, run.opts
    records = [r.to_json() for c in cells for r in c.records]
    summaries = [sim.cell_summary(c) for c in cells]
    total = overall(cells)
    if fmt == "json":
        doc = envelope(run.model, run.p, rule=sim.rule, target=run.target.name,
                       vision=o["vision"], engine=o["engine"], substeps=o["substeps"],
                       **sim.doc_extras(run.controls),
                       seed=o["seed"],
                       strategy=_strategy_doc(run), summary=total, cells=summaries,
                       records=records)
        out(dumps_json(doc) + "\n")
        return
    rows = [sim.text_row(r) for r in records]
    if fmt == "csv":
        out(format_rows(rows, "csv", sim.trial_columns + sim.csv_columns))
        return
    used = _strategy_doc(run)
    what = (f"{run.target.name} catch, {run.what}, strategy {used['source']} ({used['choices']}"
            + (f"; {used['conditions']}" if "conditions" in used else "") + ")"
            if used else sim.header(run.controls, run.model))
    steps = f" at {o['substeps']} steps a tick" if o["substeps"] is not None else ""
    from catchplan.finger import simulated

    out(format_rows(rows, "text", sim.trial_columns,
                    header=f"{what}, vision {o['vision']}, engine {o['engine']}{steps}; "
                           f"{finger_text(simulated(run.p), run.model)}; rule: {sim.rule}"))
    out("\n" + format_rows(summaries, "text", sim.cell_columns(run.model),
                           header=f"per {run.target.axis.name}"))
    out(f"# all: {total['caught']}/{total['trials']} caught, rate {total['rate']:.2f} "
        f"(95 % Wilson {total['wilson95_low']:.2f}-{total['wilson95_high']:.2f})\n")


def _strategy_doc(run: _Request) -> dict | None:
    """Which strategy the run used and its choice at each value (None: no strategy)."""
    from catchplan.validation import strategy as st

    if run.strategy is None:
        return None
    doc = {"source": run.strategy.source, "command": run.strategy.command,
           "choices": st.describe(run.strategy, run.values)}
    note = st.conditions_note(run.strategy, run.p.as_dict())
    if note:  # a strategy tested under other conditions than its design's
        doc["conditions"] = note
    return doc


def _replay_line(path, line_no) -> dict:
    """Line ``line_no`` of the sweep log ``path``, or a one-line refusal."""
    from catchplan.validation import sweep

    if path is None or line_no is None:
        raise InputError("--replay FILE and --line N go together")
    p_ = Path(path)
    if not p_.exists():
        raise InputError(f"--replay {path!r} does not exist")
    lines, _ = sweep.read_log(p_)
    if line_no > len(lines):
        raise InputError(f"--line {line_no}: the log has {len(lines)} finished trials")
    line = lines[line_no - 1]
    if "setup" not in line:
        raise InputError(f"--line {line_no} of {path!r} is not a sweep trial")
    return line


def _replay_job(path, line_no, line: dict, engine):
    """The job of a log line (in ``engine`` where given), its engine as logged, and its
    parameters and trial; a set-up this code cannot run is refused naming the log."""
    import dataclasses

    from catchplan.validation import sweep

    try:
        job = sweep.job_from_line(line)
        logged = job.engine
        if engine is not None:
            job = dataclasses.replace(job, engine=engine)
        require_engine(job.engine, job.vision)
        p, trial = sweep.job_trial(job)
    except CatchplanError as exc:
        raise InputError(f"--replay {path!r} line {line_no}: {exc}") from None
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"--replay {path!r} line {line_no}: its set-up cannot be read "
                         f"({type(exc).__name__}: {exc})") from None
    return job, logged, p, trial


def _verdict(got: dict, logged: dict) -> tuple[bool, str]:
    """Whether a replayed record is the logged one, and the words that say so."""
    from catchplan.validation import sweep

    now = sweep.as_logged(got, logged)
    if now == logged:
        added = sweep.added_since(got, logged)
        return True, "the same record" + (f" (this version adds {', '.join(added)})"
                                          if added else "")
    differ = [k for k in logged if now.get(k) != logged[k]]
    return False, f"({', '.join(differ[:6])}{', ...' if len(differ) > 6 else ''} differ)"


def _replay(path, line_no, substeps, gui, frames_dir, fmt, engine=None) -> None:
    """Run line ``line_no`` of the sweep log ``path`` again; in ``engine`` (or at
    ``substeps``) where given, which makes it the same trial in other physics."""
    from catchplan.validation import sweep

    line = _replay_line(path, line_no)
    frames_folder(frames_dir)
    job, logged, p, trial = _replay_job(path, line_no, line, engine)
    sim = sweep.sim_target(job.target)
    rec = sim.run(p, trial, substeps=substeps, gui=gui, frames=frames_dir is not None)
    got = rec.to_json()
    same, words = _verdict(got, line["record"])
    if frames_dir is not None and rec.frames:
        _replay_frames(sim, rec, Path(frames_dir), line_no, p)
    if job.engine != logged or substeps is not None:
        steps = f" at {substeps} steps a tick" if substeps is not None else ""
        note(f"line {line_no} run again in {job.engine}{steps} (the log's: {logged}, "
             f"its default step): {words if same else 'a different record ' + words}")
    else:
        note(f"line {line_no} replayed: {words if same else 'a DIFFERENT record ' + words}")
    if fmt == "json":
        from catchplan.versions import versions

        setup = line.get("setup", {})
        out(dumps_json({"model": setup.get("model"), "preset": setup.get("preset"),
                        "params": setup.get("params"), "versions": versions(),
                        "target": job.target, "line": line_no, "same_record": same,
                        "engine": job.engine, "substeps": substeps,
                        "cell": line["cell"], "record": got}) + "\n")
    else:
        out(format_rows([sim.text_row(got)], fmt, sim.trial_columns))


def _replay_frames(sim, rec, folder: Path, line_no: int, p) -> None:
    from catchplan.validation.filmstrip import save_filmstrip

    ax = sim.core.axis
    target = folder / f"replay-line{line_no}-seed{rec.seed}.png"
    where = f"{ax.name} = {ax.from_si(rec.axis_value):g} {ax.unit}"
    save_filmstrip(rec.frames, target, f"replay of line {line_no}: {where}, "
                   f"{'caught' if rec.caught else 'not caught'} (seed {rec.seed})",
                   rec.frame_event, _film_marks(sim, p, rec))
    note(f"wrote {target}")
