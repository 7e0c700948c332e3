r"""``catchplan referee``: the knock, or the two strikes, alone -- in each engine, against every model.

A referee case is one set-up (a D and alpha_d for the ball, a theta for the cylinder) run in
one engine with the true state and nothing in the way (:data:`OVERRIDES`: no drop scatter,
no vision noise, latency or lost frames; the ideal vision hands the controller the true
position), the finger driven to pass the planned q1d at the planned speed exactly as in a
catch, and stopped as soon as the action is measured (:meth:`.episode.Episode.acted`). Its
row holds what happened and every registered model's prediction *at the contact that
happened* (measured root angle and speed, or measured tip velocities and stagger): the
impact models are compared with the engine without the controller's timing error.

The engines disagree where their contact models do; that spread is what any model error
must be read against.

A contact can only begin at a step, so one run samples the case at one phase of the touch
between two steps. ``phases`` > 1 runs each case that many times, the drop raised by
k / phases of the distance the target falls in one step (:func:`phase_height`), and the
spread then holds each engine's own variation over the phases as well.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

from catchplan.errors import CatchplanError, OutOfReach
from catchplan.params import GRAVITY, Params

from .engines import ENGINES
from .targets.base import RefereeSpec
from .targets import SIM_TARGETS
from .engines.world import TICK

#: What a referee case leaves out of the catch (set on the parameters for its run).
OVERRIDES = {"drop.scatter": 0.0, "vision.noise_px": 0.0, "vision.drop_rate": 0.0,
             "vision.latency_ms": 0.0}


def spec(target: str) -> RefereeSpec:
    """The referee side of ``target`` (:attr:`.targets.base.SimTarget.referee`)."""
    got = SIM_TARGETS.get(target).referee
    if got is None:
        raise CatchplanError(f"catchplan referee has no case of --target {target}")
    return got


def referee_params(p: Params) -> Params:
    """``p`` without what a referee case leaves out (:data:`OVERRIDES`)."""
    return p.replace(OVERRIDES, source="referee", note="the action alone: true state")


#: Where the models are evaluated, for the tables: ``contact`` -- at the contact as the
#: design sees the finger (the measured root angle and speed or tip velocities, the ball's
#: tip joint at 90 deg at rest; a row's ``error``); ``finger`` -- at the finger as it was
#: (the ball's root and tip joints' measured angles and speeds, for the models that take
#: them; ``error_finger``).
AT = ("contact", "finger")


#: Which measurement the tables compare the models with: ``read`` -- the record's
#: measured quantity as the episode read it (the ball's velocity at the end of the first
#: tick it is off the finger, ``alpha_meas_deg``); ``knock`` -- right after the action
#: (the ball's, that reading with the flight's gravity taken out, ``alpha_knock_deg``).
MEASURED = ("read", "knock")


def _field(option: str, value: str, fields: Mapping[str, str | None], what: str) -> str:
    """The record field that ``option value`` names among ``fields`` (value -> field, None
    where this target has none); CatchplanError, one line, saying the records have no
    ``what``, where it has none."""
    got = fields.get(value)
    if got is None:
        known = ", ".join(k for k, v in fields.items() if v is not None)
        raise CatchplanError(f"{option} {value}: this target's records have no {what} "
                             f"(known: {known})")
    return got


def measured_key(rs: RefereeSpec, measured: str) -> str:
    """The record field of the measurement ``measured`` (:data:`MEASURED`)."""
    return _field("--measured", measured, {"read": rs.measured, "knock": rs.measured_knock},
                  "such measurement")


def predicted_key(rs: RefereeSpec, at: str) -> str:
    """The record field of the predictions ``at`` (:data:`AT`)."""
    return _field("--at", at, {"contact": rs.predicted, "finger": rs.at_finger},
                  "predictions there")


def at(rows: Sequence[dict], target: str, where: str) -> list[dict]:
    """Referee rows with their ``error`` the one ``where`` (:data:`AT`); CatchplanError
    where none of them has it (a document written before it was recorded)."""
    predicted_key(spec(target), where)
    if where == "contact":
        return list(rows)
    if not any(r.get("error_finger") for r in rows):
        raise CatchplanError("--at finger: the document has no predictions at the finger "
                             "(written before they were recorded); run the referee again")
    return [{**r, "error": r.get("error_finger") or {}} for r in rows]


def error(rs: RefereeSpec, measured: float | None, predicted: float | None) -> float:
    """A model's error at one case: measured - predicted (deg), or for ``relative`` its
    share of the measured value, in %; NaN where either is missing."""
    if measured is None or predicted is None:
        return math.nan
    if rs.relative:
        return 100.0 * (measured - predicted) / measured if measured else math.nan
    return measured - predicted


def run_case(p: Params, target: str, value: float, engine: str, model: str,
             controls: Mapping[str, Any], substeps: int | None = None) -> dict:
    """One referee case: the row of ``target`` at axis ``value`` (SI) in ``engine``."""
    sim, rs = SIM_TARGETS.get(target), spec(target)
    trial = rs.narrow(dataclasses.replace(sim.trial(value, 0, model, "ideal", controls),
                                          engine=engine))
    try:
        rec = sim.run(referee_params(p), trial, substeps=substeps, until_acted=True).to_json()
    except OutOfReach as exc:  # out of the finger's reach: a result, not a crash
        rec = {sim.core.axis.key: sim.cell_value(value), "reachable": False, "reason": str(exc)}
        if rs.control is not None:
            flag, key = rs.control
            rec[key] = controls.get(flag, 0.0)
    return row(target, engine, rec)


def row(target: str, engine: str, rec: dict) -> dict:
    """The referee row of a record: the engine, the kept keys, and every model's error."""
    rs = spec(target)
    out: dict[str, Any] = {"engine": engine}
    out.update({k: rec.get(k) for k in rs.keys})
    out["reachable"] = rec.get("reachable", True)
    preds = rec.get(rs.predicted) or {}
    out["error"] = {name: error(rs, rec.get(rs.measured), v) for name, v in preds.items()}
    if rs.at_finger is not None:
        out["error_finger"] = {name: error(rs, rec.get(rs.measured), v)
                               for name, v in (rec.get(rs.at_finger) or {}).items()}
    if rec.get(rs.measured) is None:
        fallback = rec.get("fallback")
        out["reason"] = (f"no strike ({fallback})" if fallback else
                         rec.get("reason", "") or "the action was not measured")
    return out


def phase_height(p: Params, engine: str, phase: float, substeps: int | None = None) -> float:
    r"""The drop height [m] that moves the target's touch ``phase`` (a fraction, 0 <= phase
    < 1) of a step later: ``drop.height`` raised by the distance it falls in that part of
    one of ``engine``'s steps at the speed it falls there,
    :math:`h + \phi \sqrt{2 g h}\, \Delta t` (the drop starts at rest).

    >>> from catchplan.params import load
    >>> from catchplan.validation.engines import DEFAULT_ENGINE
    >>> round((phase_height(load(), DEFAULT_ENGINE, 0.5) - 1.0) * 1e6, 1)  # um, at 62.5 us a step
    138.4
    """
    h = p.drop.height
    if phase == 0:
        return h
    world = ENGINES.get(engine).world_class()
    dt = TICK / (substeps or world.default_substeps(p))
    return h + phase * math.sqrt(2.0 * GRAVITY * h) * dt


def run(p: Params, target: str, values: Sequence[float], engines: Sequence[str], model: str,
        controls_for: Sequence[Mapping[str, Any]] = ({},), substeps: int | None = None,
        progress=None, phases: int = 1) -> list[dict]:
    """Every case: each value, each set of controls (the ball's alpha_d), each engine and,
    with ``phases`` > 1, each phase of the touch (a row's ``phase``, k / phases of a step;
    :func:`phase_height`), in that order. ``progress(done, total)`` is told after each case."""
    for e in engines:
        ENGINES.get(e)
    if phases < 1:
        raise ValueError(f"phases must be 1 or more, not {phases!r}")
    rows = []
    total = len(values) * len(controls_for) * len(engines) * phases
    for v in values:
        for controls in controls_for:
            for e in engines:
                for k in range(phases):
                    if phases == 1:
                        rows.append(run_case(p, target, v, e, model, controls, substeps))
                    else:
                        q = p.replace({"drop.height": phase_height(p, e, k / phases, substeps)},
                                      source="referee", note=f"touch phase {k}/{phases}")
                        rows.append({**run_case(q, target, v, e, model, controls, substeps),
                                     "phase": k / phases})
                    if progress is not None:
                        progress(len(rows), total)
    return rows


def spread(rows: Sequence[dict], target: str) -> list[dict]:
    r"""Per case (the rows that differ only in engine and phase): the engines' measured
    values (a list per engine where it ran several phases), their spread (largest -
    smallest over every engine and phase; in % of the mean for a relative quantity; NaN
    unless two engines measured), every model's largest absolute error over the engines and
    phases, and whether that error is within the spread
    (the spread test of a model against the engines' disagreement):

    .. math:: \max_E |x_E - \hat x_{m,E}| \le \max_E x_E - \min_E x_E + \delta,

    :math:`\hat x_{m,E}` model m's prediction at the contact engine E had, :math:`\delta`
    the target's ``spread_margin`` (0.5 deg, 5 %); ``within_spread[m]`` is None where the
    case lacks a spread (fewer than two engines measured) or the model an error."""
    rs = spec(target)
    case_keys = list(rs.case)
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in case_keys), []).append(r)
    out = []
    for key, case_rows in groups.items():
        every: dict[str, list] = {}
        for r in case_rows:
            every.setdefault(r["engine"], []).append(r.get(rs.measured))
        got = {e: vs[0] if len(vs) == 1 else vs for e, vs in every.items()}
        vals = [v for vs in every.values() for v in vs if v is not None]
        engines_measured = sum(any(v is not None for v in vs) for vs in every.values())
        s = max(vals) - min(vals) if engines_measured > 1 else math.nan
        if rs.relative and vals and s == s:
            s = 100.0 * s / abs(sum(vals) / len(vals))
        models = sorted({m for r in case_rows for m in r["error"]})
        worst = {m: max((abs(r["error"][m]) for r in case_rows if m in r["error"]
                         and r["error"][m] == r["error"][m]), default=math.nan) for m in models}
        inside = {m: None if s != s or w != w else bool(w <= s + rs.spread_margin)
                  for m, w in worst.items()}
        out.append({**dict(zip(case_keys, key)), "measured": got, "spread": s,
                    "worst_error": worst, "within_spread": inside})
    return out


def spread_counts(cases: Sequence[dict]) -> dict[str, tuple[int, int]]:
    """Per model, over the cases of :func:`spread`: (cases within the engines' spread,
    cases that could be tested)."""
    counts: dict[str, tuple[int, int]] = {}
    for c in cases:
        for m, ok in c["within_spread"].items():
            got, n = counts.get(m, (0, 0))
            if ok is not None:
                got, n = got + ok, n + 1
            counts[m] = (got, n)
    return counts


def model_errors(rows: Sequence[dict], target: str, against: str | None = None,
                 by: str = "engine") -> list[dict]:
    """Per group (the rows' ``by``: an engine, or a sweep's cell) and model, over the rows
    where both the measurement and the prediction exist: the number of cases, the mean
    error, the mean and largest absolute error, how many are within the target's ``tolerance``
    (1 deg for the ball's U_alpha, 10 % for the cylinder's omega), and against the model
    ``against`` (default: the target's default) on the same cases: in how many this one is
    the closer (``closer``, of the untied) and the sign test's two-sided p -- the table that
    says which model describes an engine best, and whether the difference is more than
    chance. Each row has ``error``: its errors by model (:func:`error`)."""
    from catchplan.stats import sign_test
    from catchplan.targets import TARGETS

    rs = spec(target)
    against = against or TARGETS.get(target).default_model
    engines = list(dict.fromkeys(r[by] for r in rows))
    models = sorted({m for r in rows for m in r["error"]})
    out = []
    for e in engines:
        mine = [r["error"] for r in rows if r[by] == e]
        for m in models:
            errs = [x[m] for x in mine if m in x and x[m] == x[m]]
            if not errs:
                continue
            mags = [abs(x) for x in errs]
            pairs = [(abs(x[m]), abs(x[against])) for x in mine
                     if m in x and against in x and x[m] == x[m] and x[against] == x[against]]
            closer = sum(a < b for a, b in pairs)
            farther = sum(a > b for a, b in pairs)
            out.append({by: e, "model": m, "cases": len(errs),
                        "mean_err": sum(errs) / len(errs), "mean_abs_err": sum(mags) / len(mags),
                        "max_abs_err": max(mags),
                        "within": sum(x <= rs.tolerance for x in mags),
                        "closer": f"{closer}/{closer + farther}",
                        "sign_p": math.nan if m == against else sign_test(closer, farther)})
    return out
