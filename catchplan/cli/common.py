"""What every command shares: parameter options, number lists, output formats, errors."""

from __future__ import annotations

import csv
import io
import json
import math
import sys
from collections.abc import Callable, Sequence
from typing import Any

import click

from catchplan.errors import CatchplanError

FORMATS = ("text", "csv", "json")


class InputError(CatchplanError):
    """Bad command-line input found by the CLI itself."""


# --- number lists ---------------------------------------------------------------------------


def parse_numbers(text: str, name: str, low: float = -math.inf, high: float = math.inf,
                  low_open: bool = False, high_open: bool = False, unit: str = "") -> list[float]:
    """Parse ``a,b,c`` and ``start:stop:step`` (stop included) into checked numbers."""
    out: list[float] = []
    rng = f"{'(' if low_open else '['}{_g(low)}, {_g(high)}{')' if high_open else ']'}"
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
    return out


def _g(x: float) -> str:
    return ("inf" if x > 0 else "-inf") if math.isinf(x) else f"{x:g}"


def ball_simulation_request(d_text: str, alpha_deg: float) -> list[float]:
    """The checked D list [cm] of a ball simulation (validate, sweep), after checking that
    ``--alpha`` [deg] is in range."""
    Ds = parse_numbers(d_text, "--D", low=0.0, high=20.0, low_open=True, unit="cm")
    if not math.isfinite(alpha_deg) or not -180.0 < alpha_deg <= 180.0:
        raise InputError(f"--alpha={alpha_deg:g} is out of range; valid range (-180, 180] deg")
    return Ds


def simulation_models() -> list[str]:
    """Every impact model a simulator command takes: the ball's and the cylinder's."""
    from catchplan.cylinder import CYLINDER_MODELS
    from catchplan.models import BALL_MODELS

    return sorted(set(BALL_MODELS.names()) | set(CYLINDER_MODELS.names()))


def target_model(target: str, model: str | None) -> str:
    """``--model`` checked against the target's models (its default where not given)."""
    from catchplan.cylinder import CYLINDER_MODELS, DEFAULT_CYLINDER_MODEL
    from catchplan.models import BALL_MODELS, DEFAULT_BALL_MODEL

    if target == "cylinder":
        models, default, other = CYLINDER_MODELS, DEFAULT_CYLINDER_MODEL, "ball"
    else:
        models, default, other = BALL_MODELS, DEFAULT_BALL_MODEL, "cylinder"
    model = model or default
    if model not in models.names():
        raise InputError(f"--model {model!r} is a {other} model; for the {target} use one of "
                         f"{', '.join(models.names())}")
    return model


def parse_thetas(text: str | None, default: str) -> list[float]:
    """The checked ``--theta`` list [deg] of a cylinder simulation."""
    return parse_numbers(text if text is not None else default, "--theta", low=-90.0,
                         high=90.0, low_open=True, high_open=True, unit="deg")


def trial_progress(done: int, total: int) -> None:
    """``catchplan: trial k/n`` on stderr, rewritten in place (nothing for a lone trial)."""
    if total > 1:
        click.echo(f"\rcatchplan: trial {done}/{total}", err=True, nl=done == total)


# --- parameters ----------------------------------------------------------------------------


def param_options(f: Callable) -> Callable:
    """``--preset``, ``--config`` and repeated ``--set KEY=VALUE``."""
    f = click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
                     help="Override one parameter (SI units; see `catchplan params`). Repeatable.")(f)
    f = click.option("--config", type=click.Path(dir_okay=False), default=None,
                     help="TOML config file (as written by `catchplan params --format toml`).")(f)
    f = click.option("--preset", default="namiki2004", show_default=True,
                     help="Named parameter set.")(f)
    return f


def load_params(preset: str, config: str | None, sets: Sequence[str]):
    from catchplan import params

    overrides = dict(params.parse_assignment(s) for s in sets)
    return params.load(preset, config, overrides)


def simulation_params(preset: str, config: str | None, sets: Sequence[str],
                      noise_px: float | None = None, latency_ms: float | None = None):
    """:func:`load_params` with ``--noise-px`` and ``--latency-ms`` as their parameters."""
    extra = list(sets)
    if noise_px is not None:
        extra.append(f"vision.noise_px={noise_px}")
    if latency_ms is not None:
        extra.append(f"vision.latency_ms={latency_ms}")
    return load_params(preset, config, extra)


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
    """Data, on stdout."""
    sys.stdout.write(text)
    sys.stdout.flush()
