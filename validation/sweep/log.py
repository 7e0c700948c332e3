"""A sweep's log: append-only JSON Lines, one finished trial per line, and what reads it.

Each line is ``{"cell": ..., "trial": i, "seed": s, "record": ..., "setup": ...,
"versions": ...}``, flushed and synced to disk as it is written, by one process at a time
(:func:`locked`). A reader takes only a file whose every complete line is a finished trial
(:func:`read_log`), drops a torn last line, and counts each (cell, trial) once
(:func:`unique`). Records grow, never change (:func:`as_logged`, :func:`added_since`).
"""

from __future__ import annotations

import contextlib
import json
import math
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np



from .jobs import LEGACY_TARGET, SweepError, cell_key


#: A record's fields that hold a value per registered model (a model registered after a
#: record was written adds its own value to each).
PER_MODEL = ("alpha_at_contact_deg", "alpha_at_finger_deg", "omega_at_contact_rad_s",
             "omega_pred_rad_s", "impulse_pred_N_s", "omega_from_impulse_rad_s")


def as_logged(got: dict, logged: dict) -> dict:
    """``got`` cut to what ``logged`` holds: the fields records gained after ``logged`` was
    written left out, and the per-model fields (:data:`PER_MODEL`) cut to the models it
    has. Records grow, never change (docs/design.md): a record replays when
    ``as_logged(got, logged) == logged``, every committed field and every older model's
    value bit for bit."""
    out = {k: v for k, v in got.items() if k in logged}
    for key in _per_model(got, logged):
        out[key] = {m: got[key][m] for m in logged[key] if m in got[key]}
    return out


def added_since(got: dict, logged: dict) -> list[str]:
    """What ``got`` holds that ``logged`` does not: new fields, and ``field.model`` for
    each model's value new to a per-model field."""
    out = [k for k in got if k not in logged]
    for key in _per_model(got, logged):
        out += [f"{key}.{m}" for m in got[key] if m not in logged[key]]
    return out


def _per_model(got: dict, logged: dict) -> list[str]:
    """The per-model fields (:data:`PER_MODEL`) both records hold as a value per model."""
    return [k for k in PER_MODEL if isinstance(logged.get(k), dict) and isinstance(got.get(k), dict)]


#: How every log line starts (``json.dumps`` of a line dict): a last line without its
#: newline is a torn trial only if it begins so.
LINE_START = b'{"cell": '


def read_log(path: Path) -> tuple[list[dict], int]:
    """The complete lines of a log and the byte length they occupy.

    A last line without its newline that begins like a trial line is a write torn by a
    kill: it is not counted (and a resumed sweep drops it). Anything else that is not a
    finished trial -- a foreign file, a hand-edited line, a field of the wrong type -- is
    refused with :class:`SweepError`; nothing then writes to the file.
    """
    if not path.exists():
        return [], 0
    if not path.is_file():
        raise SweepError(f"{path}: not a regular file, so not a sweep log")
    data = path.read_bytes()
    lines: list[dict] = []
    good = 0
    for raw in data.splitlines(keepends=True):
        if not raw.endswith(b"\n"):
            if raw.startswith(LINE_START) or LINE_START.startswith(raw):
                break
            raise SweepError(f"{path}: line {len(lines) + 1} is not a trial; not a sweep log "
                             f"(left untouched)")
        try:
            line = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError):
            line = None
        why = _not_a_trial(line)
        if why:
            raise SweepError(f"{path}: line {len(lines) + 1} is not a finished trial ({why}); "
                             f"not a sweep log, or edited (left untouched)")
        lines.append(line)
        good += len(raw)
    return lines, good


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _not_a_trial(line) -> str:
    """Why a parsed log line is not a finished trial ("" if it is one)."""
    if not isinstance(line, dict):
        return "not a JSON object"
    cell = line.get("cell")
    if not isinstance(cell, dict) or not cell or not all(_number(v) for v in cell.values()):
        return "its cell is not a set of numbers"
    for key in ("trial", "seed"):
        v = line.get(key)
        if not isinstance(v, int) or isinstance(v, bool) or v < 0:
            return f"its {key} is not a whole number"
    rec = line.get("record")
    if not isinstance(rec, dict) or not isinstance(rec.get("caught"), bool):
        return "its record has no caught: true/false"
    setup = line.get("setup")
    if not isinstance(setup, dict) or not isinstance(setup.get("params"), dict):
        return "it has no set-up"
    return ""


def unique(lines: Sequence[dict]) -> list[dict]:
    """The lines with each (cell, trial) once, the first kept (two writers on one log, or a
    file joined from two, would otherwise count a trial twice)."""
    seen, out = set(), []
    for ln in lines:
        key = (cell_key(ln["cell"]), int(ln["trial"]))
        if key not in seen:
            seen.add(key)
            out.append(ln)
    return out


def lock_path(path: Path) -> Path:
    """The writer lock's file of the log at ``path``: hidden beside it (``.LOG.lock``)."""
    path = Path(path)
    return path.with_name(f".{path.name}.lock")


@contextlib.contextmanager
def locked(path: Path) -> Iterator[None]:
    """Hold the log's writer lock (``filelock``, beside the log as the hidden ``.LOG.lock``)
    for the duration: a second sweep on the same log is refused in one line instead of
    writing every trial twice. The empty lock file stays, hidden (deleting it while another
    process may be opening it would let two writers in)."""
    from filelock import FileLock, Timeout

    lock = FileLock(lock_path(path))
    try:
        lock.acquire(timeout=0)
    except Timeout:
        raise SweepError(f"{path}: another sweep is writing this log; wait for it to finish "
                         f"or give another --out") from None
    except OSError as exc:
        raise SweepError(f"{path}: cannot lock the log ({exc.strerror or exc})") from None
    try:
        yield
    finally:
        lock.release()


def _json_default(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    raise TypeError(f"not JSON: {type(v).__name__}")


def line_target(line: dict) -> str:
    """The target a log line belongs to (logs of the ball predate the field)."""
    return (line.get("setup") or {}).get("target", LEGACY_TARGET)
