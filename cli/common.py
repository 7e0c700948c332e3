"""What every command shares: parameter options, number lists, output formats, errors."""

from __future__ import annotations

import csv
import io
import json
import math
import sys
from pathlib import Path
from collections.abc import Callable, Sequence
from typing import Any

import click

from catchplan.errors import CatchplanError

FORMATS = ("text", "csv", "json")


class InputError(CatchplanError):
    """Bad command-line input found by the CLI itself."""


# --- number lists ---------------------------------------------------------------------------


#: The least difference between two values of one list (the tables print six decimals).
DISTINCT = 1e-6


def parse_numbers(text: str, name: str, low: float = -math.inf, high: float = math.inf,
                  low_open: bool = False, high_open: bool = False, unit: str = "") -> list[float]:
    """Parse ``a,b,c`` and ``start:stop:step`` (stop included) into checked numbers."""
    out: list[float] = []
    # an infinite end is never in the range: its bracket is open
    rng = (f"{'(' if low_open or math.isinf(low) else '['}{_g(low)}, "
           f"{_g(high)}{')' if high_open or math.isinf(high) else ']'}")
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            raise InputError(f"{name} {text!r}: empty entry; give numbers like 2,4,6 or 2:8:2")
        pieces = part.split(":")
        try:
            nums = [float(x) for x in pieces]
        except ValueError:
            raise InputError(f"{name} {part!r} is not a number; give numbers like 2,4,6 "
                             f"or 2:8:2") from None
        if any(not math.isfinite(x) for x in nums):
            raise InputError(f"{name} {part!r} is not finite; valid range {rng} {unit}".rstrip())
        if len(nums) == 1:
            vals = nums
        elif len(nums) == 3:
            start, stop, step = nums
            if step == 0 or (stop - start) * step < 0:
                raise InputError(f"{name} {part!r}: step {step:g} does not lead from "
                                 f"{start:g} to {stop:g}")
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            if n > 100000:
                raise InputError(f"{name} {part!r} has {n} values; at most 100000")
            vals = [start + i * step for i in range(n)]
        else:
            raise InputError(f"{name} {part!r}: use a number or start:stop:step")
        for v in vals:
            below = v < low or (low_open and v == low)
            above = v > high or (high_open and v == high)
            if below or above:
                raise InputError(f"{name}={v:g} is out of range; valid range {rng} {unit}".rstrip())
        out.extend(round(v, 12) for v in vals)
    seen: set[float] = set()
    for v in out:
        if v in seen:
            raise InputError(f"{name} {text!r}: {v:g} is given twice (each value once, so no "
                             f"trial or row is counted twice)")
        seen.add(v)
    ordered = sorted(out)
    for a, b in zip(ordered, ordered[1:]):
        if b - a < DISTINCT:  # tables print six decimals at most: these would read alike
            raise InputError(f"{name} {text!r}: {a!r} and {b!r} are closer than {DISTINCT:g} "
                             f"and would print alike; give values at least that far apart")
    return out


def _g(x: float) -> str:
    return ("inf" if x > 0 else "-inf") if math.isinf(x) else f"{x:g}"


class LiveChoice(click.Choice):
    """A choice whose values are read from a function when they are needed (a registry's
    names), so an entry registered after import is offered too."""

    def __init__(self, names: Callable[[], Sequence[str]], case_sensitive: bool = True):
        self._names = names
        self.case_sensitive = case_sensitive

    @property
    def choices(self) -> tuple[str, ...]:
        return tuple(self._names())

    @choices.setter
    def choices(self, value) -> None:  # click's __init__ and copies set it; the names rule
        pass


class InputPath(click.Path):
    """A file the command reads: as given, or -- a relative path that names nothing in the
    working directory -- the source checkout's file of that path
    (:func:`catchplan.io.find_input`: the committed records read from anywhere)."""

    def __init__(self) -> None:
        super().__init__(dir_okay=False)

    def convert(self, value, param, ctx):
        from catchplan.io import find_input

        got = super().convert(value, param, ctx)
        return got if got is None else str(find_input(got))


def target_names() -> list[str]:
    from catchplan.targets import TARGETS

    return TARGETS.names()


def target_option(f: Callable) -> Callable:
    """``--target`` with the registered targets as its choices."""
    return click.option("--target", type=LiveChoice(target_names),
                        default=lambda: target_names()[0], show_default=target_names()[0],
                        help="What is caught (`catchplan models` lists the targets).")(f)


# --- the targets' own options ------------------------------------------------------------


def _declared(kind: str) -> list[tuple[str, Any]]:
    """(target name, :class:`catchplan.validation.targets.base.Control`) of every registered
    target: its ``controls`` (``validate``'s options) or its strategy's design ``option``."""
    from catchplan.validation.targets import SIM_TARGETS

    out: list[tuple[str, Any]] = []
    for t in SIM_TARGETS:
        if kind == "controls":
            out += [(t.name, c) for c in t.controls]
        elif t.strategy.option is not None:
            out.append((t.name, t.strategy.option))
    return out


def _option(owners: list[str], c) -> click.Option:
    """The click option of control ``c``, which the targets ``owners`` declare."""
    who = ", ".join(o.capitalize() for o in owners)
    text = f"{who}: {c.help}" if c.help else who
    if c.is_flag:
        return click.Option([c.flag, c.name], is_flag=True, default=False, help=text)
    kind = str if isinstance(c.default, str) else float
    shown = c.unset is not None
    return click.Option([c.flag, c.name], type=kind, default=c.unset, show_default=shown,
                        metavar=c.metavar or None, help=text)


def _axis_options(command: str) -> list[click.Option]:
    """One option per target axis (``--D`` for the ball, ``--theta`` for the cylinder) from
    the registry of targets, with the axis's one default; each stores its text as
    ``axis_<key>`` (one option serves targets that share a flag)."""
    from catchplan.targets import TARGETS

    seen: dict[str, list] = {}
    for t in TARGETS:
        seen.setdefault(t.axis.flag, []).append(t)
    out = []
    for flag, ts in seen.items():
        ax = ts[0].axis
        default = ax.default
        names = "/".join(x.name.capitalize() for x in ts)
        out.append(click.Option([flag, f"axis_{ax.key}"], default=None, metavar=ax.unit.upper(),
                                help=f"{names}: {ax.description} [{ax.unit}]: a list or "
                                     f"start:stop:step.  [default: {default}]"))
    return out


class TargetCommand(click.Command):
    """A command whose options include the ones the registered targets declare: their axes
    (where the callback is decorated with :func:`axis_options`, placed after
    ``--target``), and their controls or their strategies' design options (``targets=
    ("controls",)`` or ``("design",)``). They are made from the registries when the command
    is built and made again, where a registry has changed, whenever it runs: a target
    registered anywhere, a test file's included, gets its options and its help."""

    def __init__(self, *args, targets: tuple[str, ...] = (), **kwargs):
        super().__init__(*args, **kwargs)
        self._kinds = targets
        self._axes = getattr(self.callback, "__catchplan_axes__", None)
        self._own = list(self.params)
        self._key: tuple = ()
        self.refresh()

    def _registries(self) -> tuple:
        from catchplan.targets import TARGETS

        key: tuple = tuple(id(t) for t in TARGETS)
        if self._kinds:
            key += tuple((name, id(c)) for kind in self._kinds for name, c in _declared(kind))
        return key

    def refresh(self) -> None:
        """Make the targets' options again if the registries hold others than they were
        made from (the same option objects otherwise: click orders them by identity)."""
        key = self._registries()
        if key == self._key:
            return
        axes = _axis_options(self._axes) if self._axes is not None else []
        by: dict[str, tuple[list[str], Any]] = {}
        for kind in self._kinds:
            for name, c in _declared(kind):
                by.setdefault(c.name, ([], c))[0].append(name)
        own = list(self._own)
        at = next((i + 1 for i, o in enumerate(own) if o.name == "target"), 0)
        self.params[:] = [*own[:at], *axes, *own[at:],
                          *(_option(owners, c) for owners, c in by.values())]
        self._help_option = None
        self._key = key

    def make_context(self, info_name, args, parent=None, **extra):
        self.refresh()
        return super().make_context(info_name, args, parent=parent, **extra)


def declared_controls() -> list[Any]:
    """Every registered target's controls, each name once (the first declaration)."""
    seen: dict[str, Any] = {}
    for _, c in _declared("controls"):
        seen.setdefault(c.name, c)
    return list(seen.values())


def every_model() -> list[str]:
    """Every impact model of every target."""
    from catchplan.targets import TARGETS

    return sorted({n for t in TARGETS for n in t.models.names()})


def model_option(f: Callable) -> Callable:
    """``--model``: any registered model; the target's own are checked when it runs."""
    return click.option("--model", type=LiveChoice(every_model), default=None,
                        help="Impact model that plans the knock (ball) or the strike (cylinder); "
                             "default: the target's (`catchplan models` lists them).")(f)


def engine_names() -> list[str]:
    from catchplan.validation.engines import ENGINES

    return ENGINES.names()


def engines_help() -> str:
    """Every registered engine, what it is, and the extra that installs it, for a help text
    (read from the registry: a new engine appears in every command's help)."""
    from catchplan.validation.engines import ENGINES

    return "; ".join(f"{n}: {e.summary} (catchplan[{e.extra}])" for n, e in ENGINES.items())


def default_engine() -> str:
    """The engine every command uses unless told (:data:`.engines.DEFAULT_ENGINE`)."""
    from catchplan.validation.engines import DEFAULT_ENGINE

    return DEFAULT_ENGINE


def referees() -> list[str]:
    """The engines ``catchplan referee`` runs unless told (:func:`.engines.referees`)."""
    from catchplan.validation.engines import referees as registered

    return registered()


def engine_option(f: Callable) -> Callable:
    """``--engine``: a registered physics engine (the registry's default unless given)."""
    return click.option("--engine", type=LiveChoice(engine_names), default=default_engine(),
                        show_default=True,
                        help=f"Physics engine. {engines_help()}.")(f)


#: ``--at`` and ``--measured``'s values: :data:`catchplan.validation.referee.AT` and
#: ``MEASURED`` (a test holds them equal; the CLI does not import the simulator to read them).
AT_CHOICES = ("contact", "finger")
MEASURED_CHOICES = ("read", "knock")


def at_option(reader: str) -> Callable:
    """``--at``: where the models are evaluated, for the model-error tables of ``reader``
    (the option it goes with: ``--summary``, ``--model-errors``)."""
    return click.option(
        "--at", "at_", type=click.Choice(AT_CHOICES), default="contact", show_default=True,
        help=f"With {reader}: the models at the contact as the design sees the finger "
             "(measured root angle and speed, the ball's tip joint at 90 deg at rest) or at "
             "the finger as it was (the ball's root and tip joints' measured angles and "
             "speeds; the models that take them).")


def measured_option(reader: str) -> Callable:
    """``--measured``: which measurement the model-error tables of ``reader`` compare with."""
    return click.option(
        "--measured", "measured", type=click.Choice(MEASURED_CHOICES), default="read",
        show_default=True,
        help=f"With {reader}: the measurement as read (the ball's velocity at the end of the "
             "first tick it is off the finger) or right after the knock (that velocity with "
             "the flight's gravity taken out: the direction the knock gave; the ball's "
             "records since it was recorded).")


def require_engine(engine: str, vision: str = "ideal", p=None, gui: bool = False,
                   film: bool = False) -> None:
    """Refuse, in one line, what the engine cannot do here (:meth:`.engines.Engine.refuse`:
    not installed, parameters ``p`` it cannot simulate, rendered vision, a GUI or a
    filmstrip it cannot give)."""
    from catchplan.validation.engines import ENGINES

    ENGINES.get(engine).refuse(p, vision, gui=gui, film=film)


def get_target(name: str):
    from catchplan.targets import TARGETS

    return TARGETS.get(name)


def axis_values(target, text: str | None, default: str, simulated: bool = True) -> list[float]:
    """The checked values [its unit] of ``target``'s axis from ``text`` (``default`` where
    None), within the range a simulator command (``simulated``) or a table takes."""
    ax = target.axis
    r = ax.simulated if simulated else ax.table
    return parse_numbers(text if text is not None else default, ax.flag, low=r.low, high=r.high,
                         low_open=r.low_open, high_open=r.high_open, unit=ax.unit)


def axis_options(command: str) -> Callable[[Callable], Callable]:
    """Give a :class:`TargetCommand` one option per target axis (``--D``, ``--theta``), read
    from the registry of targets; the command gets them as ``axis_<key>`` keywords (text or
    None). ``command`` ("table", "validate", ...) picks the default shown in the help."""

    def decorate(f: Callable) -> Callable:
        f.__catchplan_axes__ = command  # type: ignore[attr-defined]
        return f
    return decorate


def axis_text(target, opts: dict) -> str | None:
    """The text given to ``target``'s axis option, after refusing another target's."""
    from catchplan.targets import TARGETS

    for other in TARGETS:
        if other.axis.flag != target.axis.flag and opts.get(f"axis_{other.axis.key}") is not None:
            raise InputError(f"{other.axis.flag} is for --target {other.name}; the "
                             f"{target.name} takes {target.axis.flag}")
    return opts.get(f"axis_{target.axis.key}")


class Progress:
    """Progress of long work on stderr: a bar (``click.progressbar``, with the time left)
    where stderr is a terminal; elsewhere -- a log, a pipe, CI -- nothing while it runs and
    one line at the end, so a log holds no carriage returns. Nothing for a single step."""

    def __init__(self, total: int, label: str = "trials"):
        import time

        self.total, self.label, self.done, self.caught = total, label, 0, 0
        self.t0 = time.perf_counter()
        self.tty = sys.stderr.isatty()
        self.bar = None
        if self.tty and total > 1:
            self.bar = click.progressbar(length=total, label=f"catchplan: {label}",
                                         file=sys.stderr, show_eta=True, show_pos=True)
            self.bar.__enter__()

    def __call__(self, done: int, total: int, caught: int | None = None) -> None:
        """``done`` of ``total`` finished (``caught`` of them, where known)."""
        step, self.done = done - self.done, done
        if caught is not None:
            self.caught = caught
        if self.bar is not None:
            self.bar.update(step)
        if done >= total:
            self.finish()

    def finish(self) -> None:
        import time

        if self.bar is not None:
            self.bar.__exit__(None, None, None)
            self.bar = None
        elif self.total > 1 and self.done:
            caught = f", {self.caught} caught" if self.caught else ""
            click.echo(f"catchplan: {self.done} {self.label} in "
                       f"{time.perf_counter() - self.t0:.0f} s{caught}", err=True)
        self.total = 0  # once


def trial_progress(done: int, total: int) -> None:
    """A :class:`Progress` for the trials of one command, made on the first call (``done``
    0, before the first trial: its time counts every trial)."""
    global _TRIALS
    if done == 0 or _TRIALS is None:
        _TRIALS = Progress(total)
        if done == 0:
            return
    _TRIALS(done, total)


_TRIALS: Progress | None = None


# --- parameters ----------------------------------------------------------------------------


def param_options(f: Callable) -> Callable:
    """``--preset``, ``--config`` and repeated ``--set KEY=VALUE``."""
    f = click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
                     help="Override one parameter (SI units; see `catchplan params`). Repeatable.")(f)
    f = click.option("--config", type=InputPath(), default=None,
                     help="TOML config file (as written by `catchplan params --format toml`).")(f)
    f = click.option("--preset", default="namiki2004", show_default=True,
                     help="Named parameter set.")(f)
    return f


def conditions_option(f: Callable) -> Callable:
    """``--conditions NAME``: a named set of test conditions (the drop, the vision) over the
    preset, under the config and ``--set``."""
    from catchplan import params

    return click.option("--conditions", "conditions", default=None, metavar="NAME",
                        type=LiveChoice(params.condition_names),
                        help="Named test conditions over the preset (how the target is "
                             "dropped and seen; `realistic`: 5 mm of scatter in and across "
                             "the catch plane). A strategy runs under any conditions.")(f)


def refuse_clashes(outputs: dict[str, str | None], inputs: dict[str, Any]) -> None:
    """Refuse, before any work, an output path that is one of the command's inputs (a
    config, a strategy, a log, a document) or another output's: writing it would destroy
    the input, or one output would overwrite the other. ``outputs`` and ``inputs`` map each
    option's flag to its path (None: not given; an input may be a list of paths)."""
    import os

    def where(path: str) -> str:
        return os.path.realpath(os.path.expanduser(path))

    given_in = [(flag, v) for flag, vs in inputs.items() if vs is not None
                for v in ([vs] if isinstance(vs, (str, os.PathLike)) else vs)]
    seen: dict[str, str] = {}
    for flag, path in outputs.items():
        if path is None:
            continue
        w = where(str(path))
        for in_flag, src in given_in:
            if where(str(src)) == w:
                raise InputError(f"{flag} {str(path)!r} is also the {in_flag} file: writing "
                                 f"it would destroy that input; give another {flag}")
        if w in seen:
            raise InputError(f"{seen[w]} and {flag} name one file ({str(path)!r}): one would "
                             f"overwrite the other")
        seen[w] = flag


def load_params(preset: str, config: str | None, sets: Sequence[str],
                conditions: str | None = None):
    from catchplan import params

    overrides: dict[str, float] = {}
    for s in sets:
        key, value = params.parse_assignment(s)
        if key in overrides:
            raise InputError(f"--set {key} is given twice; give each key once")
        overrides[key] = value
    return params.load(preset, config, overrides, conditions=conditions)


def simulation_params(preset: str, config: str | None, sets: Sequence[str],
                      noise_px: float | None = None, latency_ms: float | None = None,
                      conditions: str | None = None):
    """:func:`load_params` with ``--noise-px`` and ``--latency-ms`` as their parameters."""
    extra = list(sets)
    if noise_px is not None:
        extra.append(f"vision.noise_px={noise_px}")
    if latency_ms is not None:
        extra.append(f"vision.latency_ms={latency_ms}")
    return load_params(preset, config, extra, conditions)


def frames_folder(frames_dir: str | None):
    """The ``--frames`` folder, made if missing; None without the option."""
    from pathlib import Path

    if frames_dir is None:
        return None
    fd = Path(frames_dir)
    if fd.exists() and not fd.is_dir():
        raise InputError(f"--frames {frames_dir!r} is not a folder")
    fd.mkdir(parents=True, exist_ok=True)
    return fd


def pick_columns(text: str | None, default: Sequence[str], rows: Sequence[dict]) -> list[str]:
    """The columns named in ``text`` (comma-separated), each a field of ``rows``; the
    ``default`` ones without it."""
    if text is None:
        return list(default)
    have = list(dict.fromkeys([*default, *(k for r in rows for k in r)]))
    names = [c.strip() for c in text.split(",")]
    if not all(names):
        raise InputError(f"--columns {text!r}: an empty name; give names like D_cm,q1d_deg")
    unknown = [c for c in names if c not in have]
    if unknown:
        raise InputError(f"--columns: no column {unknown[0]!r}; the table has {', '.join(have)}")
    return names


def format_option(f: Callable) -> Callable:
    return click.option("--format", "fmt", type=click.Choice(FORMATS), default="text",
                        show_default=True, help="Output format on stdout.")(f)


# --- output --------------------------------------------------------------------------------


def _json_safe(v: Any) -> Any:
    if isinstance(v, float):
        if math.isnan(v):
            return None
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return v
    if isinstance(v, dict):
        return {k: _json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_safe(x) for x in v]
    if hasattr(v, "item"):
        return _json_safe(v.item())
    return v


def dumps_json(obj: Any) -> str:
    return json.dumps(_json_safe(obj), indent=2, allow_nan=False)


def finger_text(p, model: str) -> str:
    """The finger ``model`` plans for under ``p`` (:func:`catchplan.finger.describe`), for
    the header of an output."""
    from catchplan import finger
    from catchplan.targets import TARGETS

    for t in TARGETS:
        if model in t.models:
            dynamics = getattr(t.models.get(model), "finger_dynamics", "effective_mass")
            return finger.describe(p, dynamics)
    return finger.describe(p)


def envelope(model: str, p, **rest) -> dict:
    """The top of every JSON document: model, params, and what made it."""
    from catchplan.versions import versions

    return {"model": model, "preset": p.preset, "params": p.to_json(),
            "versions": versions(), **rest}


def _cell(v: Any, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isnan(v):
            return "-"
        return f"{v:.{digits}f}" if abs(v) < 1e6 else f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        return " ".join(_cell(x, 2) for x in v) or "-"
    return str(v)


def format_rows(rows: Sequence[dict], fmt: str, columns: Sequence[str], header: str = "",
                doc: dict | None = None, digits: dict[str, int] | None = None) -> str:
    """Rows as an aligned text table, CSV, or (with ``doc``) a JSON document."""
    if fmt == "json":
        return dumps_json({**(doc or {}), "rows": list(rows)}) + "\n"
    if fmt == "csv":
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(columns)
        for r in rows:
            w.writerow([_csv(r.get(c)) for c in columns])
        return buf.getvalue()
    digits = digits or {}
    cells = [[_cell(r.get(c), digits.get(c, 2)) for c in columns] for r in rows]
    widths = [max([len(c)] + [len(row[i]) for row in cells]) for i, c in enumerate(columns)]
    numeric = [all(isinstance(r.get(c), (int, float)) and not isinstance(r.get(c), bool)
                   for r in rows) for c in columns]

    def just(x: str, w: int, num: bool) -> str:
        return x.rjust(w) if num else x.ljust(w)

    lines = [f"# {header}"] if header else []
    lines.append("  ".join(just(c, w, n) for c, w, n in zip(columns, widths, numeric)).rstrip())
    lines += ["  ".join(just(x, w, n) for x, w, n in zip(row, widths, numeric)).rstrip()
              for row in cells]
    return "\n".join(lines) + "\n"


def _csv(v: Any) -> Any:
    if isinstance(v, float) and math.isnan(v):
        return ""
    if isinstance(v, (list, tuple)):
        return " ".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in v)
    if isinstance(v, float):
        return repr(v)
    return v


def note(msg: str) -> None:
    """A message for the user, on stderr."""
    click.echo(f"catchplan: {msg}", err=True)


def out(text: str) -> None:
    """Data, on stdout; a stdout that cannot take it (a full disk, a closed file) is one
    line on stderr and exit status 2."""
    if sys.stdout is None:  # the shell closed it (``>&-``)
        raise InputError("cannot write the output: standard output is closed")
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        import os

        sys.stdout = open(os.devnull, "w")  # nothing more to flush at exit
        raise InputError(f"cannot write the output: {exc.strerror or exc}") from None


#: The largest referee document read [bytes] (the committed ones are under 0.5 MB).
REFEREE_DOC_MAX_BYTES = 64 << 20


def load_referee_doc(name: str) -> dict:
    """A ``catchplan referee --format json`` document, or a one-line refusal (exit 2): a
    regular file of at most :data:`REFEREE_DOC_MAX_BYTES` (a FIFO or a device is never
    opened), JSON, with its target, engines and records in their shapes."""
    import json

    path = Path(name)
    if not path.exists():
        raise click.BadParameter(f"{name!r} does not exist", param_hint="DOC")
    if not path.is_file():
        raise click.BadParameter(f"{name!r} is not a regular file", param_hint="DOC")
    try:
        with open(path, "rb") as fh:
            raw = fh.read(REFEREE_DOC_MAX_BYTES + 1)
    except OSError as exc:
        raise click.BadParameter(f"{name!r} cannot be read: {exc.strerror or exc}",
                                 param_hint="DOC") from None
    if len(raw) > REFEREE_DOC_MAX_BYTES:
        raise click.BadParameter(f"{name!r} is over {REFEREE_DOC_MAX_BYTES >> 20} MiB; not a "
                                 f"referee document", param_hint="DOC")
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError):
        doc = None
    why = _referee_doc_problem(doc)
    if why:
        raise click.BadParameter(f"{name!r} is not a `catchplan referee --format json` "
                                 f"document ({why})", param_hint="DOC")
    return doc


def _number(v: Any) -> bool:
    return v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))


def _referee_doc_problem(doc: Any) -> str:
    """What keeps ``doc`` from being a referee document ("" where nothing does)."""
    if not isinstance(doc, dict) or "engines" not in doc or "records" not in doc:
        return "no engines and records"
    from catchplan.validation.targets import SIM_TARGETS

    target = doc.get("target", "ball")
    if not isinstance(target, str) or target not in SIM_TARGETS \
            or SIM_TARGETS.get(target).referee is None:
        return f"target {target!r} is not one the referee runs"
    engines, records = doc["engines"], doc["records"]
    if not isinstance(engines, list) or not all(isinstance(e, str) for e in engines):
        return "engines is not a list of names"
    if not isinstance(records, list) or not records:
        return "no records"
    rs = SIM_TARGETS.get(target).referee
    assert rs is not None
    for i, r in enumerate(records, 1):
        if not isinstance(r, dict):
            return f"record {i} is not an object"
        if r.get("engine") not in engines:
            return f"record {i}'s engine is missing or not one of its engines"
        for key in rs.case:
            if not _number(r.get(key)):
                return f"record {i}'s {key} is not a number"
        for key in ("error", "error_finger"):
            err = r.get(key, {})
            if not isinstance(err, dict) or not all(isinstance(k, str) and _number(v)
                                                    for k, v in err.items()):
                return f"record {i}'s {key} is not a number per model"
        if "error" not in r and r.get("reachable", True):
            return f"record {i} has no error"
        if not _number(r.get(rs.measured)):
            return f"record {i}'s {rs.measured} is not a number"
    return ""


def referee_label(doc: dict) -> str:
    """What a referee document changed (:func:`catchplan.outputs.plots.referee_label`)."""
    from catchplan.outputs import plots

    return plots.referee_label(doc)
