"""Print the result tables of README.md and docs/ from the committed records.

Run from the repository root with the project installed::

    python experiments/tables.py            # every table
    python experiments/tables.py ball-controls cylinder-controls   # some

Each table is read off the logs and documents in figures/ with the same library functions
the command line's summaries use (``catchplan sweep --summary``, ``catchplan referee
--summary``), so a table in the docs is a command's output, not a hand-made one;
``tests/test_docs.py`` holds the docs to them.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan import stats
from catchplan.validation import referee, sweep
from catchplan.validation.targets.cylinder import in_step

ROOT = Path(__file__).resolve().parents[1]
FIG = ROOT / "figures"


def _log(name: str) -> list[dict]:
    lines, _ = sweep.read_log(FIG / name)
    return lines


def _doc(name: str) -> dict:
    return json.loads((FIG / name).read_text())


def p_text(p: float) -> str:
    """A p-value as the tables print it: two figures, exponent without padding."""
    if p < 1e-3:
        mant, exp = f"{p:.1e}".split("e")
        return f"{mant}e{int(exp)}"
    return f"{p:.2g}"


def sgn(x: float, unit: str = "°") -> str:
    """A signed angle with a true minus (−20°, +5°, 0°)."""
    if round(x, 6) == 0:
        return f"0{unit}"
    return f"{'+' if x > 0 else '−'}{abs(x):g}{unit}"


def table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def _key(r: dict, *names: str) -> tuple:
    return tuple(round(float(r[n]), 9) for n in names)


def _count(r: dict, which: str = "") -> str:
    return f"{r[which + 'caught']}/{r[which + 'reachable']}"


def _versus(r: dict) -> str:
    return f"{_count(r, 'control_')} (p = {p_text(r['fisher_p'])})"


def ball_controls() -> str:
    """The ball strategy against its controls (README, docs/results.md)."""
    strat = _log("ball-strategy.jsonl")
    alpha0 = {_key(r, "D_cm", "drop.scatter"): r
              for r in sweep.compare_logs(strat, _log("ball-alpha0.jsonl"))}
    paper = {_key(r, "D_cm", "drop.scatter"): r
             for r in sweep.compare_logs(strat, _log("ball-paper.jsonl"))}
    offset = {_key(r, "D_cm", "drop.scatter", "q1d_offset"): r
              for r in sweep.compare(_log("ball-offset.jsonl"), "q1d_offset", 0.0)}
    passive = {_key(r, "D_cm", "drop.scatter"): r
               for r in sweep.compare(_log("ball-passive.jsonl"), "passive", 0.0)}
    rows = []
    for k, r in alpha0.items():
        D, s = k
        rows.append([f"{D:g} cm", f"{s * 1000:g} mm", f"{_count(r)} ({sgn(r['alpha_d'])})",
                     _versus(r), _versus(paper[k]), _versus(offset[(D, s, 20.0)]),
                     _versus(offset[(D, s, -20.0)]), _versus(passive[k])])
    return table(["D", "scatter", "strategy (α_d)", "α_d = 0 (the paper's)", "`paper` model",
                  "q1d + 20° ¹", "q1d − 20° ¹", "passive ¹"], rows)


def ball_strategy() -> str:
    """The preset's ball strategy, per D (docs/results.md)."""
    import tomllib

    doc = tomllib.loads((ROOT / "catchplan/presets/strategies/namiki2004-ball.toml").read_text())
    cells = sorted(doc["choice"], key=lambda c: c["D_cm"])
    head = ["D"] + [f"{c['D_cm']:g} cm" for c in cells]
    return table(head, [["α_d"] + [sgn(c["alpha_d_deg"]) for c in cells],
                        ["confirmed"] + [f"{c['caught']}/{c['trials'] - c['unreachable']}"
                                         for c in cells]])


def ball_alpha_bands() -> str:
    """Per D of the alpha_d sweep: the catching alpha_d, and the design's pick
    (:func:`catchplan.validation.design.choose`)."""
    from catchplan import params
    from catchplan.validation import design
    from catchplan.validation.targets import sim_target

    lines = _log("ball-alpha.jsonl")
    setup = lines[0]["setup"]
    p = params.load(setup["preset"], overrides={k: float(v) for k, v in setup["params"].items()})
    summary = sweep.summarize(lines)
    rows_by_D: dict[float, list[dict]] = {}
    for r in summary:
        rows_by_D.setdefault(float(r["D_cm"]), []).append(r)
    picks = {float(r["D_cm"]): r for r in design.choose(summary, sim_target("ball"), p,
                                                         setup["model"])}
    rows = []
    for D, cells in rows_by_D.items():
        good = sorted(float(c["alpha_d"]) for c in cells
                      if c["trials"] and c["caught"] / c["trials"] >= 0.9)
        band = f"{sgn(good[0])} … {sgn(good[-1])}" if good else "none"
        pk = picks[D]
        cell = next(c for c in cells if float(c["alpha_d"]) == float(pk["alpha_d"]))
        rows.append([f"{D:g} cm", band, sgn(pk["alpha_d"]), f"{cell['caught']}/{cell['trials']}",
                     f"{pk['window_deg']:.2f}°"])
    return table(["D", "catching α_d (≥ 9/10)", "chosen α_d", "its cell",
                  "q1 window (U_α ± 1°)"], rows)


def cylinder_theta() -> str:
    """The cylinder strategy per theta, both signs (README, docs/results.md)."""
    pos, neg = _doc("cylinder-theta.json"), _doc("cylinder-theta-neg.json")

    def by_theta(doc):
        out: dict[float, list[dict]] = {}
        for r in doc["records"]:
            out.setdefault(abs(float(r["theta_deg"])), []).append(r)
        return out

    P, N = by_theta(pos), by_theta(neg)
    thetas = sorted(P)

    def caught(rs):
        """Caught of the trials; ¹ where some called the strike off (inside the grasp
        tolerance), ² where some were out of the strikers' reach (a plain close)."""
        if not rs:
            return ""
        mark = "".join(m for m, why in ((" ¹", "no turn needed"), (" ²", "out of reach"))
                       if any(r["fallback"].startswith(why) for r in rs))
        return f"{sum(r['caught'] for r in rs)}/{len(rs)}{mark}"

    def struck(rs):
        if not rs:
            return ""
        s = [r for r in rs if r.get("strike_dt_ms") is not None]
        step = [r for r in s if abs(r["strike_dt_ms"]) <= 1.0]
        return f"{len(s)}, {len(step)}" if s else "0"

    head = ["θ"] + [f"{t:g}°" for t in thetas]
    return table(head, [
        ["strategy, θ > 0"] + [caught(P.get(t)) for t in thetas],
        ["… of which struck, and in step (\\|Δt\\| ≤ 1 ms)"] + [struck(P.get(t)) for t in thetas],
        ["strategy, θ < 0 (mirrored)"] + [caught(N.get(t)) for t in thetas],
        ["… of which struck, and in step"] + [struck(N.get(t)) for t in thetas]])


def cylinder_controls() -> str:
    """The cylinder strike against its controls with drop scatter (README, results)."""
    plain = {_key(r, "theta_deg", "drop.scatter"): r
             for r in sweep.compare(_log("cylinder-plain.jsonl"), "plain", 0.0)}
    late = {_key(r, "theta_deg", "drop.scatter"): r
            for r in sweep.compare(_log("cylinder-late.jsonl"), "strike_offset_ms", 0.0)}
    open_ = {_key(r, "theta_deg", "drop.scatter"): r
             for r in sweep.compare(_log("cylinder-open.jsonl"), "open_hand", 0.0)}
    nopalm = {_key(r, "theta_deg", "drop.scatter"): r
              for r in sweep.compare(_log("cylinder-nopalm.jsonl"), "plain", 0.0)}
    rows = []
    for k, r in plain.items():
        th, s = k
        rows.append([f"{th:g}°", f"{s * 1000:g} mm", _count(r), _versus(r), _versus(late[k]),
                     _versus(open_[k]), _count(nopalm[k]), _count(nopalm[k], "control_")])
    return table(["θ", "scatter", "strike", "plain close", "F2 3 ms late ¹", "open hand ¹",
                  "strike, no palm", "plain, no palm"], rows)


def _errors(doc: dict) -> dict:
    """Per (engine, model): the referee's model-error row of a document."""
    return {(m["engine"], m["model"]): m for m in referee.model_errors(doc["records"],
                                                                        doc["target"])}


#: pybullet's step documents: (document, the README's label, docs/engines.md's label).
STEPS = (("referee-ball-substeps8.json", "8 substeps", "8 substeps"),
         ("referee-ball.json", "16 substeps (the default)", "16 (the default)"),
         ("referee-ball-substeps32.json", "32 substeps", "32"),
         ("referee-ball-substeps64.json", "64 substeps", "64"))
#: How the tables name an engine.
ENGINE_NAME = {"pybullet": "pybullet", "mujoco": "MuJoCo", "drake": "Drake"}


def _mean_max(x: dict, unit: str = "°") -> str:
    """A model-error row's mean and largest |error|: "0.31° (0.78°)"."""
    return f"{x['mean_abs_err']:.2f}{unit} ({x['max_abs_err']:.2f}{unit})"


def referee_steps() -> str:
    """routh and coulomb against pybullet's step (README)."""
    rows = []
    for name, label, _ in STEPS:
        e = _errors(_doc(name))
        c, r = e[("pybullet", "coulomb")], e[("pybullet", "routh")]
        rows.append([label, _mean_max(c), str(c["within"]), _mean_max(r), str(r["within"])])
    n = _errors(_doc("referee-ball.json"))[("pybullet", "routh")]["cases"]
    return table([f"pybullet, {n} cases", "`coulomb`: mean \\|error\\| (max)", "within 1°",
                  "`routh`: mean \\|error\\| (max)", "within 1°"], rows)


def ball_knock() -> str:
    """Every model's error at the knocks of whole catches, per cell (README)."""
    models = ["routh", "stronge", "coulomb", "compliant", "paper"]
    rows, within, total = [], dict.fromkeys(models, 0), 0
    for r in sweep.model_errors(_log("ball-knock.jsonl")):
        head = [f"{r['D_cm']:g} cm", sgn(r["alpha_d"])]
        if not r["measured"]:
            rows.append(head + ["unreachable"] + [""] * len(models))
            continue
        total += r["measured"]
        for m in models:
            within[m] += r[f"{m}_within"]
        rows.append(head + [str(r["measured"])] + [
            f"{r[m + '_mean_abs']:.2f}° ({r[m + '_max_abs']:.2f}°)" for m in models])
    rows.append(["**within 1°**", "", str(total)] + [str(within[m]) for m in models])
    return table(["D", "α_d", "trials"] + [f"`{m}`" for m in models], rows)


def ball_knock_finger() -> str:
    """``routh`` at the contact the design sees against every tip-state model at the
    finger as it was, per cell of the whole catches' knocks (README)."""
    at_contact = {_key(r, "D_cm", "alpha_d"): r for r in sweep.model_errors(_log("ball-knock.jsonl"))}
    models = ["routh", "stronge", "compliant"]
    rows, within, total = [], dict.fromkeys(["contact"] + models, 0), 0
    for r in sweep.model_errors(_log("ball-knock.jsonl"), at="finger"):
        head = [f"{r['D_cm']:g} cm", sgn(r["alpha_d"])]
        if not r["measured"]:
            continue
        c = at_contact[_key(r, "D_cm", "alpha_d")]
        total += r["measured"]
        within["contact"] += c["routh_within"]
        for m in models:
            within[m] += r[f"{m}_within"]
        rows.append(head + [str(r["measured"]), f"{c['routh_mean_abs']:.2f}° ({c['routh_max_abs']:.2f}°)"]
                    + [f"{r[m + '_mean_abs']:.2f}° ({r[m + '_max_abs']:.2f}°)" for m in models])
    rows.append(["**within 1°**", "", str(total), str(within["contact"])]
                + [str(within[m]) for m in models])
    return table(["D", "α_d", "trials", "`routh` at the contact"]
                 + [f"`{m}` at the finger" for m in models], rows)


def _cells(log: str, at: str, measured: str = "read") -> dict:
    """A log's per-cell model errors (:func:`sweep.model_errors`) by (D, alpha_d)."""
    return {_key(r, "D_cm", "alpha_d"): r
            for r in sweep.model_errors(_log(log), at=at, measured=measured)}


#: The columns of :func:`ball_knock_fine`: (log, where, measurement, model, heading).
FINE_COLUMNS = (
    ("ball-knock.jsonl", "finger", "read", "routh", "pybullet, as read"),
    ("ball-knock.jsonl", "finger", "knock", "routh", "pybullet, after the knock"),
    ("ball-knock-fine.jsonl", "finger", "read", "routh", "pybullet-fine, as read"),
    ("ball-knock-fine.jsonl", "finger", "knock", "routh", "pybullet-fine, after the knock"),
    ("ball-knock-fine.jsonl", "contact", "knock", "coulomb",
     "`coulomb` at the contact, pybullet-fine, after the knock"),
)


def ball_knock_fine() -> str:
    """The whole catches' knocks: `routh` at the finger as it was in pybullet and in
    pybullet at its converged step (``--engine pybullet-fine``), the measurement as read
    and right after the knock, per cell (README)."""
    cols = [_cells(log, at, measured) for log, at, measured, _, _ in FINE_COLUMNS]
    rows, within, total = [], [0] * len(cols), [0, 0]
    for k, r in cols[0].items():
        if not r["measured"] or not all(k in c and c[k]["measured"] for c in cols):
            continue
        fine = cols[2][k]
        total[0] += r["measured"]
        total[1] += fine["measured"]
        cells = [f"{r['D_cm']:g} cm", sgn(r["alpha_d"]), f"{r['measured']} / {fine['measured']}"]
        for i, (c, (_, _, _, m, _)) in enumerate(zip(cols, FINE_COLUMNS)):
            within[i] += c[k][f"{m}_within"]
            cells.append(f"{c[k][m + '_mean_abs']:.2f}° ({c[k][m + '_max_abs']:.2f}°)")
        rows.append(cells)
    rows.append(["**within 1°**", "", f"{total[0]} / {total[1]}"] + [str(w) for w in within])
    return table(["D", "α_d", "trials"] + [h if h.startswith("`") else f"`routh`, {h}"
                                           for *_, h in FINE_COLUMNS], rows)


def ball_knock_fine_summary() -> str:
    """Over all the whole catches' knocks: `routh` at the finger in each engine, as read
    and right after the knock; `coulomb` at the contact (README)."""
    rows = []
    for log, engine in (("ball-knock.jsonl", "pybullet"), ("ball-knock-fine.jsonl", "pybullet-fine")):
        for at, m in (("finger", "routh"), ("contact", "coulomb")):
            for measured, label in (("read", "as read"), ("knock", "after the knock")):
                errs = _record_errors(log, at, measured, m)
                rows.append([engine, f"`{m}` at the {at}", label, str(len(errs)),
                             f"{_signed(sum(errs) / len(errs), 2)}°",
                             f"{sum(abs(e) for e in errs) / len(errs):.2f}°",
                             f"{max(abs(e) for e in errs):.2f}°",
                             str(sum(abs(e) <= 1.0 for e in errs))])
    return table(["engine", "model", "measured", "knocks", "mean error", "mean \\|error\\|",
                  "max \\|error\\|", "within 1°"], rows)


def _record_errors(log: str, at: str, measured: str, model: str) -> list[float]:
    """Every knock's measured - ``model`` [deg] of a ball log (``at``, ``measured`` as in
    :func:`sweep.model_errors`)."""
    rs = referee.spec("ball")
    pred, got = referee.predicted_key(rs, at), referee.measured_key(rs, measured)
    out = []
    for ln in sweep.unique(_log(log)):
        rec = ln["record"]
        if rec.get(got) is not None and (rec.get(pred) or {}).get(model) is not None:
            out.append(referee.error(rs, rec[got], rec[pred][model]))
    return out


#: Bullet's step with and without its contact position correction: (document, engine, label).
FINE_STEPS = (("referee-ball.json", "pybullet", "pybullet, 16 (the default)"),
              ("referee-ball-substeps64.json", "pybullet", "pybullet, 64"),
              ("referee-ball-fine-64.json", "pybullet-fine", "pybullet-fine at 64"),
              ("referee-ball-fine.json", "pybullet-fine", "pybullet-fine, 256 (its default)"),
              ("referee-ball-fine-1024.json", "pybullet-fine", "pybullet-fine at 1024"))


def referee_fine_steps() -> str:
    """coulomb and routh at the contact against Bullet's step, with its position
    correction (pybullet) and without (pybullet-fine) (docs/engines.md)."""
    rows = []
    for name, engine, label in FINE_STEPS:
        e = _errors(_doc(name))
        cells = [label]
        for m in ("coulomb", "routh"):
            x = e[(engine, m)]
            cells += [f"{_signed(x['mean_err'], 2)}°", _mean_max(x), str(x["within"])]
        rows.append(cells)
    return table(["Bullet, 39 cases", "`coulomb`: mean error", "mean \\|error\\| (max)", "within 1°",
                  "`routh`: mean error", "mean \\|error\\| (max)", "within 1°"], rows)


def referee_fine() -> str:
    """The knock alone in pybullet and pybullet-fine at several steps: ``routh`` at the
    finger against the direction as read and right after the knock (README)."""
    rows = []
    for name, engine, label in FINE_STEPS[2:] + (("referee-ball-fine.json", "pybullet",
                                                  "pybullet, 16 (the default)"),):
        recs = [r for r in _doc(name)["records"] if r["engine"] == engine
                and r.get("alpha_knock_deg") is not None
                and (r.get("alpha_at_finger_deg") or {}).get("routh") is not None]
        cells = [label, str(len(recs))]
        rs = referee.spec("ball")
        for measured in referee.MEASURED:
            key = referee.measured_key(rs, measured)
            errs = [referee.error(rs, r[key], r["alpha_at_finger_deg"]["routh"]) for r in recs]
            cells += [f"{_signed(sum(errs) / len(errs), 2)}°",
                      f"{sum(abs(e) for e in errs) / len(errs):.2f}° ({max(abs(e) for e in errs):.2f}°)"]
        rows.append(cells)
    return table(["Bullet", "cases", "as read: mean error", "mean \\|error\\| (max)",
                  "after the knock: mean error", "mean \\|error\\| (max)"], rows)


def referee_finger() -> str:
    """The knock alone: ``routh`` at the contact and at the finger in each engine, and
    the engines' spread test both ways (README)."""
    doc = _doc("referee-ball.json")
    contact = _errors(doc)
    finger = {(m["engine"], m["model"]): m for m in referee.model_errors(
        referee.at(doc["records"], "ball", "finger"), "ball")}
    spread = {w: referee.spread_counts(referee.spread(referee.at(doc["records"], "ball", w), "ball"))
              for w in ("contact", "finger")}
    rows = []
    for eng in doc["engines"]:
        c, f = contact[(eng, "routh")], finger[(eng, "routh")]
        rows.append([ENGINE_NAME[eng], str(c["cases"]), _mean_max(c), str(c["within"]),
                     _mean_max(f), str(f["within"])])
    (kc, nc), (kf, nf) = spread["contact"]["routh"], spread["finger"]["routh"]
    rows.append(["**within the engines' spread + 0.5°**", str(nc), "", f"{kc} of {nc}", "",
                 f"{kf} of {nf}"])
    return table(["engine", "cases", "`routh` at the contact: mean \\|error\\| (max)", "within 1°",
                  "`routh` at the finger", "within 1°"], rows)


def engines_ball() -> str:
    """The ball strategy and alpha_d = 0 in both engines (README)."""
    sp, sm = _log("engines-ball-strategy-pybullet.jsonl"), _log("engines-ball-strategy-mujoco.jsonl")
    ap, am = _log("engines-ball-alpha0-pybullet.jsonl"), _log("engines-ball-alpha0-mujoco.jsonl")
    vs_p = {_key(r, "D_cm"): r for r in sweep.compare_logs(sp, ap)}
    vs_m = {_key(r, "D_cm"): r for r in sweep.compare_logs(sm, am)}
    same_s = {_key(r, "D_cm"): r for r in sweep.compare_logs(sm, sp)}
    same_a = {_key(r, "D_cm"): r for r in sweep.compare_logs(am, ap)}
    rows = []
    for k, r in vs_p.items():
        m = vs_m[k]
        rows.append([f"{k[0]:g} cm", sgn(r["alpha_d"]), _count(r), _count(m), _versus(r), _versus(m),
                     f"{same_s[k]['same_verdict']}/{same_s[k]['paired']}; "
                     f"{same_a[k]['same_verdict']}/{same_a[k]['paired']}"])
    return table(["D", "α_d", "strategy, pybullet", "strategy, MuJoCo", "α_d = 0, pybullet",
                  "α_d = 0, MuJoCo", "same verdict in both engines (strategy; α_d = 0)"], rows)


def cylinder_referee() -> str:
    """The strikes alone, per theta, every model's error in both engines (docs/engines.md)."""
    doc = _doc("referee-cylinder.json")
    models = ["coulomb", "cascade", "staggered", "chain", "compliant", "normal", "paper", "push"]
    by: dict[float, dict[str, dict]] = {}
    for r in doc["records"]:
        by.setdefault(float(r["theta_deg"]), {})[r["engine"]] = r
    spread = {float(c["theta_deg"]): c["spread"] for c in referee.spread(doc["records"], "cylinder")}
    rows = []
    for th, rs in by.items():
        pb, mj = rs["pybullet"], rs["mujoco"]
        if pb["omega_meas_rad_s"] is None:
            rows.append([f"{th:g}", "no strike"] + [""] * (3 + len(models)))
            continue
        el = ", ".join(_signed(x) for x in pb["contact_elevation_deg"])
        cells = [f"{th:g}", f"{pb['omega_meas_rad_s']:.1f}", f"{mj['omega_meas_rad_s']:.1f}",
                 f"{spread[th]:.0f} %", el]
        for m in models:
            cells.append(f"{_signed(pb['error'][m], 0)} / {_signed(mj['error'][m], 0)} %")
        rows.append(cells)
    return table(["θ [°]", "ω pybullet [rad/s]", "ω MuJoCo", "spread",
                  "elevations, pybullet [°]"]
                 + [f"{m} pybullet / MuJoCo" for m in models], rows)


def _per_theta_closer(doc: dict, engine: str, model: str, than: str) -> tuple[int, int]:
    """Of a referee document's theta (each over its touch phases), how many ``model`` meets
    closer than ``than`` (mean |error| over the phases), and how many ``than`` does."""
    by: dict[float, list[dict]] = {}
    for r in doc["records"]:
        if r["engine"] == engine and r["omega_meas_rad_s"] is not None:
            by.setdefault(float(r["theta_deg"]), []).append(r["error"])
    closer = farther = 0
    for errs in by.values():
        a, b = (sum(abs(e[m]) for e in errs) / len(errs) for m in (model, than))
        closer, farther = closer + (a < b), farther + (a > b)
    return closer, farther


def cylinder_fine_strikes() -> str:
    """The strikes alone in Bullet at its step and converged: every model's error over the
    touch phases, and at 1024 sub-steps (docs/engines.md, README)."""
    models = ["cascade", "coulomb", "staggered", "chain", "compliant", "normal", "paper", "push"]
    doc = _doc("referee-cylinder-fine-phases.json")
    phases = _errors(doc)
    fine = _errors(_doc("referee-cylinder-fine-1024.json"))
    rows = []
    for m in models:
        pb, pf, pk = phases[("pybullet", m)], phases[("pybullet-fine", m)], fine[("pybullet-fine", m)]
        closer = ""
        if m != "cascade":
            k, n = _per_theta_closer(doc, "pybullet-fine", m, "cascade")
            closer = f"{k} of {k + n} (p = {p_text(stats.sign_test(k, n))})"
        rows.append([f"`{m}`", f"{pb['within']} of {pb['cases']}", _mean_max(pb, " %"),
                     f"{pf['within']} of {pf['cases']}", _mean_max(pf, " %"), closer,
                     _mean_max(pk, " %")])
    return table(["model", "pybullet: within 10 %", "mean \\|error\\| (max)",
                  "pybullet-fine: within 10 %", "mean \\|error\\| (max)",
                  "θ where closer than `cascade` (sign test)",
                  "pybullet-fine at 1024 steps, one phase"], rows)


def referee_phases() -> str:
    """The referee at one touch phase and at four: the default models against pybullet and
    the engines' spread test (README, docs/engines.md)."""
    rows = []
    for target, one, four, model, label in (
            ("ball", "referee-ball.json", "referee-ball-phases.json", "routh",
             "ball, at the contact"),
            ("ball", "referee-ball.json", "referee-ball-phases.json", "routh",
             "ball, at the finger as it was"),
            ("cylinder", "referee-cylinder.json", "referee-cylinder-phases.json", "cascade",
             "cylinder, θ = 20°–50°")):
        where = "finger" if "finger" in label else "contact"
        rs = referee.spec(target)
        cells = [label, f"`{model}`"]
        for name in (one, four):
            recs = referee.at(_doc(name)["records"], target, where)
            err = {(m["engine"], m["model"]): m for m in referee.model_errors(recs, target)}
            e = err[("pybullet", model)]
            k, n = referee.spread_counts(referee.spread(recs, target))[model]
            unit = "°" if not rs.relative else " %"
            cells += [f"{e['within']} of {e['cases']} ({e['max_abs_err']:.2f}{unit})",
                      f"{k} of {n}"]
        rows.append(cells)
    return table(["referee (true state)", "default model",
                  "one phase: within 1° / 10 % of pybullet (max \\|error\\|)",
                  "within the engines' spread + 0.5° / 5 %",
                  "four phases (`--phases 4`): within 1° / 10 % of pybullet",
                  "within the engines' spread + 0.5° / 5 %"], rows)


def cylinder_landing() -> str:
    """Per theta and close, the cylinder catches on the same seeds in pybullet, in
    pybullet with the palm in strips (``pybullet-tiled``) and in MuJoCo: the tipping the
    palm's first touch left, the catches, and the trials judged otherwise than in MuJoCo
    (``figures/cylinder-landing.json``, ``experiments/cylinder_landing.py``; README)."""
    import statistics

    engines = ("pybullet", "pybullet-tiled", "mujoco")
    doc = _doc("cylinder-landing.json")
    logs = {e: {(json.dumps(ln["cell"], sort_keys=True), ln["trial"]): ln["record"]
                for ln in sweep.unique(_log(f"engines-cylinder-{e}.jsonl"))} for e in engines}
    spin = {(r["engine"], json.dumps(r["cell"], sort_keys=True), r["trial"]): r
            for r in doc["trials"]}
    groups: dict[tuple, list[tuple[dict, ...]]] = {}
    for key, rec in logs["pybullet"].items():
        cell = json.loads(key[0])
        g = (float(cell["theta_deg"]),
             "strike" if rec.get("t_strike_s") is not None else "plain close")
        groups.setdefault(g, []).append(tuple(spin[(e,) + key] for e in engines))
    rows = []
    for (th, close), trials in sorted(groups.items()):
        cells = [f"{th:g}°", close, str(len(trials))]
        for i in range(3):  # the median over those that touched the palm
            landed = [t[i]["landing_tip_spin_rad_s"] for t in trials]
            cells.append(f"{statistics.median(v for v in landed if v is not None):.1f}")
        cells += [str(sum(t[i]["caught"] for t in trials)) for i in range(3)]
        cells += [str(sum(t[i]["caught"] != t[2]["caught"] for t in trials)) for i in range(2)]
        rows.append(cells)
    return table(["θ", "close", "trials", "tipping at landing [rad/s], median: pybullet",
                  "`pybullet-tiled`", "MuJoCo", "caught: pybullet", "`pybullet-tiled`",
                  "MuJoCo", "judged otherwise than in MuJoCo: pybullet", "`pybullet-tiled`"],
                 rows)

def _agreement_row(label: str, logs, a: str, b: str) -> list[str]:
    """One row of the verdict test: per log, the trials engines ``a`` and ``b`` ran on one
    seed and of them those judged alike, and the total."""
    cells, same, paired = [label], 0, 0
    for name in logs:
        got = sweep.compare_logs(_log(f"{name}-{a}.jsonl"), _log(f"{name}-{b}.jsonl"))
        k, n = sum(r["same_verdict"] for r in got), sum(r["paired"] for r in got)
        cells.append(f"{k} of {n}")
        same, paired = same + k, paired + n
    return cells + [f"**{same} of {paired} ({100 * same / paired:.0f} %)**"]


def engines_agreement() -> str:
    """The verdict test: the trials both engines ran on one seed (ideal vision) and
    of them those judged alike, per log pair: pybullet, and pybullet with the palm in
    strips, each against MuJoCo (README)."""
    logs = ("engines-ball-strategy", "engines-ball-alpha0", "engines-cylinder")
    rows = [_agreement_row(f"`{b}` and MuJoCo", logs, b, "mujoco")
            for b in ("pybullet", "pybullet-tiled")]
    return table(["engines (ideal vision, the same seeds)", "ball, strategy", "ball, α_d = 0",
                  "cylinder", "judged alike"], rows)


def engines_agreement_drake() -> str:
    """The verdict test with Drake: the engines logs run again in Drake (ideal vision, the
    same seeds; the cylinder's its first 10 trials a cell), judged alike with pybullet's
    and with MuJoCo's (docs/engines.md)."""
    logs = ("engines-ball-strategy", "engines-ball-alpha0", "engines-cylinder")
    rows = [_agreement_row(f"{ENGINE_NAME[o]} and Drake", logs, o, "drake")
            for o in ("pybullet", "mujoco")]
    return table(["engines (ideal vision, the same seeds)", "ball, strategy", "ball, α_d = 0",
                  "cylinder", "judged alike"], rows)


def engines_cylinder_omega() -> str:
    """The measured omega of the same seeded strikes in two engines (the engines logs'
    strike trials, ideal vision): per theta, the median of |omega_a - omega_b| / |omega_a|
    and how many lie within 10 % (docs/engines.md)."""
    import statistics

    logs = {e: {(json.dumps(ln["cell"], sort_keys=True), ln["trial"]): ln["record"]
                for ln in sweep.unique(_log(f"engines-cylinder-{e}.jsonl"))}
            for e in ("pybullet", "mujoco", "drake")}
    pairs = (("pybullet", "drake"), ("mujoco", "drake"), ("pybullet", "mujoco"))
    by: dict[float, dict[tuple, list[float]]] = {}
    for a, b in pairs:
        for key, rb in logs[b].items():
            ra, cell = logs[a].get(key), json.loads(key[0])
            if ra is None or cell["plain"]:
                continue
            wa, wb = ra.get("omega_meas_rad_s"), rb.get("omega_meas_rad_s")
            if wa is not None and wb is not None:
                by.setdefault(cell["theta_deg"], {}).setdefault((a, b), []).append(
                    abs(wa - wb) / abs(wa))
    rows = []
    for th in sorted(by):
        cells = [f"{th:g}°"]
        for pair in pairs:
            v = by[th].get(pair, [])
            cells.append(f"{100 * statistics.median(v):.0f} %, {sum(x <= 0.1 for x in v)} of "
                         f"{len(v)}" if v else "—")
        rows.append(cells)
    return table(["θ", "pybullet and Drake", "MuJoCo and Drake", "pybullet and MuJoCo"], rows)


def model_default() -> str:
    """Every model's mean (largest) error per target and engine (docs/engines.md)."""
    models = ["coulomb", "cascade", "staggered", "paper", "routh", "stronge", "compliant", "chain",
              "normal", "push"]
    rows = []
    for name, target, label, engines in (
            ("referee-ball.json", "ball", "", ("pybullet", "mujoco")),
            ("referee-ball-substeps8.json", "ball", ", 8 substeps", ("pybullet",)),
            ("referee-ball-mu0.json", "ball", ", μ = 0", ("mujoco",)),
            ("referee-cylinder.json", "cylinder", "", ("pybullet", "mujoco"))):
        e = _errors(_doc(name))
        unit = "°" if target == "ball" else " %"
        for eng in engines:
            cells = [target, ENGINE_NAME[eng] + label]
            for m in models:
                got = e.get((eng, m))
                cells.append("" if got is None else _mean_max(got, unit))
            rows.append(cells)
    return table(["target", "engine"] + [f"`{m}`" for m in models], rows)


def _signed(x: float, digits: int = 1) -> str:
    """``x`` to ``digits`` decimals with its sign and a true minus; 0 unsigned."""
    t = f"{x:+.{digits}f}"
    if float(t) == 0:
        return f"{0:.{digits}f}"
    return t.replace("-", "−")


def referee_experiments() -> str:
    """routh's error in each referee experiment (docs/engines.md)."""
    rows = []
    for name, label, engines in (
            ("referee-ball.json", "preset", ("pybullet", "mujoco")),
            ("referee-ball-mu0.json", "`contact.mu=0`", ("pybullet", "mujoco")),
            ("referee-ball-short.json", "`contact.duration=0.00025` ¹", ("mujoco",)),
            ("referee-ball-mu0-short.json", "`contact.mu=0 contact.duration=0.00025` ¹", ("mujoco",)),
            ("referee-ball-fast-friction.json", "`mujoco.fast_friction=1`", ("mujoco",)),
            ("referee-ball-armature.json", "`hand.rotor_armature=1` (geared rotors)", ("mujoco",))):
        doc = _doc(name)
        for eng in engines:
            errs = [r["error"]["routh"] for r in doc["records"]
                    if r["engine"] == eng and r["error"].get("routh") is not None
                    and r["error"]["routh"] == r["error"]["routh"]]
            rows.append([label, ENGINE_NAME[eng], str(len(errs)),
                         _signed(sum(errs) / len(errs)) + "°",
                         f"{_signed(min(errs))} to {_signed(max(errs))}°",
                         str(sum(abs(x) <= 1.0 for x in errs))])
    return table(["experiment (`--set`)", "engine", "cases", "`routh` error: mean", "range",
                  "within 1°"], rows)


def referee_steps_signed() -> str:
    """coulomb and routh against pybullet's step, with the mean error (docs/engines.md)."""
    rows = []
    for name, _, label in STEPS:
        e = _errors(_doc(name))
        cells = [label]
        for m in ("coulomb", "routh"):
            x = e[("pybullet", m)]
            cells += [_signed(x["mean_err"], 2) + "°", _mean_max(x), str(x["within"])]
        rows.append(cells)
    return table(["pybullet", "`coulomb`: mean error", "mean \\|error\\| (max)", "within 1°",
                  "`routh`: mean error", "mean \\|error\\| (max)", "within 1°"], rows)


def referee_compliant() -> str:
    """routh against compliant in the referee experiments (docs/engines.md, README)."""
    rows = []
    for name, label, eng in (("referee-ball-mu0.json", "μ = 0, 1 ms", "mujoco"),
                             ("referee-ball-mu0-short.json", "μ = 0, 0.25 ms", "mujoco"),
                             ("referee-ball.json", "preset (μ = 0.2), 1 ms", "mujoco"),
                             ("referee-ball-short.json", "preset, 0.25 ms", "mujoco"),
                             ("referee-ball-mu0.json", "μ = 0", "pybullet"),
                             ("referee-ball.json", "preset", "pybullet")):
        e = _errors(_doc(name))
        cells = [label, ENGINE_NAME[eng]]
        for m in ("routh", "compliant"):
            x = e[(eng, m)]
            cells.append(f"{_mean_max(x)}, {x['within']} of {x['cases']}")
        rows.append(cells)
    return table(["document (`referee --summary`)", "engine",
                  "`routh`: mean \\|error\\| (max), within 1°", "`compliant`"], rows)


def cylinder_fine_sample() -> str:
    """Catch strikes drawn alike per theta from ``figures/cylinder-scatter.jsonl`` and run
    again in ``pybullet-fine``: per theta, each model's mean |error| and strikes within 10 %
    in both engines, over the strikes in step in both (README)."""
    rows_in = _doc("cylinder-fine-sample.json")["rows"]
    models = ("cascade", "staggered", "coulomb")
    engines = ("pybullet", "pybullet-fine")
    by: dict[float, list[dict]] = {}
    for r in rows_in:
        if all(in_step(r[e]) for e in engines):
            by.setdefault(float(r["cell"]["theta_deg"]), []).append(r)

    def cell(rs: list[dict], eng: str, m: str) -> str:
        err = [abs(_catch_error(r[eng], m)) for r in rs]
        return f"{sum(err) / len(err):.1f} %, {sum(e <= 10.0 for e in err)}"

    out = []
    for th, rs in sorted(by.items()):
        out.append([f"{th:g}°", f"{len(rs)} of {sum(float(r['cell']['theta_deg']) == th for r in rows_in)}"]
                   + [cell(rs, e, m) for m in models for e in engines])
    every = [r for rs in by.values() for r in rs]
    out.append(["**all**", f"{len(every)} of {len(rows_in)}"]
               + [cell(every, e, m) for m in models for e in engines])
    return table(["θ", "in step in both"]
                 + [f"`{m}` {e}: mean \\|error\\|, within 10 %" for m in models for e in engines],
                 out)


def _catch_strikes() -> list[tuple[float, dict]]:
    """(theta [deg], record) of every in-step strike (both within 1 ms, omega measured) of
    the whole catches in ``cylinder-scatter.jsonl``."""
    return [(float(ln["cell"]["theta_deg"]), ln["record"])
            for ln in sweep.unique(_log("cylinder-scatter.jsonl")) if in_step(ln["record"])]


def _catch_error(rec: dict, model: str) -> float:
    """``model``'s error at the strike that happened, in % of the measured omega."""
    return referee.error(referee.spec("cylinder"), rec["omega_meas_rad_s"],
                         rec["omega_at_contact_rad_s"][model])


def cylinder_catch_strikes() -> str:
    """Every model's error at the in-step strikes (both within 1 ms) of whole catches, per
    theta over every scatter (README)."""
    models = ["coulomb", "cascade", "staggered", "chain", "compliant", "normal", "paper", "push"]
    rows = [{"cell": f"{th:g}", "error": {m: _catch_error(rec, m)
                                          for m in rec["omega_at_contact_rad_s"]}}
            for th, rec in _catch_strikes()]
    per = {(r["cell"], r["model"]): r for r in referee.model_errors(rows, "cylinder", by="cell")}
    out = []
    for th in sorted({r["cell"] for r in rows}, key=float):
        n = per[(th, "coulomb")]["cases"]
        cells = [f"{th}°", str(n)]
        for m in models:
            x = per.get((th, m))
            cells.append("" if x is None else f"{x['mean_abs_err']:.1f} % "
                                              f"({x['max_abs_err']:.1f} %), {x['within']}")
        out.append(cells)
    return table(["θ", "in-step strikes"] + [f"`{m}`: mean \\|error\\| (max), within 10 %"
                                             if m == "coulomb" else f"`{m}`" for m in models], out)


def _strike_gain(a: str, b: str) -> str:
    """Per theta, the catches' in-step strikes within 10 % of the measured omega under
    models ``a`` and ``b``, paired (exact McNemar: a sign test on the strikes only one of
    them meets), from ``cylinder-scatter.jsonl`` (README)."""
    from catchplan.stats import sign_test

    by: dict[float, list[tuple[bool, bool]]] = {}
    for th, rec in _catch_strikes():
        ok = [abs(_catch_error(rec, m)) <= 10.0 for m in (a, b)]
        by.setdefault(th, []).append((ok[0], ok[1]))
    rows = []
    every = [x for v in by.values() for x in v]
    for th, pairs in sorted(by.items()) + [(math.nan, every)]:
        a_only = sum(x and not y for x, y in pairs)
        b_only = sum(y and not x for x, y in pairs)
        rows.append(["all" if math.isnan(th) else f"{th:g}°", str(len(pairs)),
                     str(sum(x for x, _ in pairs)), str(sum(y for _, y in pairs)),
                     f"{a_only} / {b_only}", f"{sign_test(a_only, b_only):.2g}"])
    return table(["θ", "in-step strikes", f"`{a}` within 10 %", f"`{b}`",
                  f"only `{a}` / only `{b}`", "McNemar p"], rows)


def cylinder_stagger_gain() -> str:
    """``staggered`` against ``coulomb`` at the catches' in-step strikes (README)."""
    return _strike_gain("staggered", "coulomb")


def cylinder_cascade_gain() -> str:
    """``cascade`` against ``staggered`` at the catches' in-step strikes (README)."""
    return _strike_gain("cascade", "staggered")


def cylinder_theta_models() -> str:
    """The validate runs' in-step strikes (both within 1 ms), per |theta|, both signs:
    the measured omega and each model's mean prediction at the strike that happened
    (docs/results.md)."""
    import statistics

    models = ["coulomb", "cascade", "staggered", "normal", "paper", "push", "chain", "compliant"]
    by: dict[float, list[dict]] = {}
    for name in ("cylinder-theta.json", "cylinder-theta-neg.json"):
        for r in _doc(name)["records"]:
            if in_step(r):
                by.setdefault(abs(float(r["theta_deg"])), []).append(r)
    rows = []
    for th in sorted(by):
        rs = by[th]
        meas = [r["omega_meas_rad_s"] for r in rs]
        sd = statistics.stdev(meas) if len(meas) > 1 else 0.0
        cells = [f"{th:g}°", str(len(rs)), f"{statistics.mean(meas):.1f} ± {sd:.1f}"]
        for m in models:
            preds = [r["omega_at_contact_rad_s"].get(m) for r in rs]
            preds = [x for x in preds if x is not None]
            if not preds:
                cells.append("")
                continue
            mp = statistics.mean(preds)
            cells.append(f"{mp:.1f} ({_signed(statistics.mean(meas) - mp)})")
        rows.append(cells)
    return table(["\\|θ\\|", "in-step strikes", "ω measured"] + [f"`{m}`" for m in models], rows)


def free_base() -> str:
    """``experiments/free_base.py``'s variants in both engines (README)."""
    docs = {e: _doc(f"free-base-{e}.json") for e in ("mujoco", "pybullet")}
    label = {"servoed": "as committed (R_base servoed at its posture from the reset on)",
             "free": "R_base free (the bug put back)",
             "free-plane": "free, the ball put back on the plane and both base joints at 0",
             "free-kick": "free, R_base turned 1°", "servoed-kick": "servoed, R_base turned 1°"}
    rows = []
    for v, text in label.items():
        cells = [text]
        for doc in docs.values():
            ts = doc["trials"]
            side = sum(bool(t[v]["caught"]) for t in ts)
            inv = sum(bool(t[v]["held_inverted"]) for t in ts)
            cells.append(f"{side}, {inv} of {len(ts)}")
        rows.append(cells)
    return table(["variant, at the tick the rest is judged", "MuJoCo: held on its side, upside down",
                  "pybullet"], rows)


#: The three-engine knock documents: (document, the contact's label).
ENGINES_KNOCK = (("referee-ball-engines.json", "1 ms (the preset)"),
                 ("referee-ball-engines-short.json", "0.25 ms"))


def engines_knock() -> str:
    """Each engine's U_alpha against ``routh`` and ``compliant`` over the 39 knocks, at the
    preset's 1 ms contacts and at 0.25 ms (docs/engines.md, "Drake, the third engine")."""
    rows = []
    for name, label in ENGINES_KNOCK:
        e = _errors(_doc(name))
        for eng in ("pybullet", "mujoco", "drake"):
            cells = [label, ENGINE_NAME[eng] + (" (an impulse)" if eng == "pybullet" else "")]
            for m in ("routh", "compliant"):
                x = e[(eng, m)]
                mean = f"{x['mean_err']:+.2f}".replace("-", "−")
                cells += [f"{mean}° ({x['max_abs_err']:.2f}°)", str(x["within"])]
            rows.append(cells)
    return table(["contact", "engine", "− `routh`: mean (largest \\|·\\|)", "within 1°",
                  "− `compliant`: mean (largest \\|·\\|)", "within 1°"], rows)


def engines_models() -> str:
    """Every ball model's mean (largest) |error| per engine at both contact times."""
    models = ["routh", "stronge", "coulomb", "compliant", "paper"]
    rows = []
    for name, label in ENGINES_KNOCK:
        e = _errors(_doc(name))
        for eng in ("pybullet", "mujoco", "drake"):
            rows.append([label, ENGINE_NAME[eng]] + [_mean_max(e[(eng, m)]) for m in models])
    return table(["contact", "engine"] + [f"`{m}`" for m in models], rows)


def engines_cases() -> str:
    """Per knock: U_alpha as each engine measured it at 1 ms and 0.25 ms contacts."""
    docs = [_doc(name) for name, _ in ENGINES_KNOCK]
    by = [{(r["engine"], _key(r, "D_cm", "alpha_d_deg")): r["alpha_meas_deg"]
           for r in d["records"]} for d in docs]
    rows = []
    for D, a in sorted({k for _, k in by[0]}):
        cells = [f"{D:g} cm", f"{a:+g}°".replace("+0°", "0°").replace("-", "−")]
        got = [b[(eng, (D, a))] for b in by for eng in ("pybullet", "mujoco", "drake")]
        if all(x is None for x in got):
            continue  # out of the finger's reach: no knock in any engine
        rows.append(cells + [f"{x:.2f}°".replace("-", "−") for x in got])
    return table(["D", "α_d", "pybullet, 1 ms", "MuJoCo, 1 ms", "Drake, 1 ms",
                  "pybullet, 0.25 ms", "MuJoCo, 0.25 ms", "Drake, 0.25 ms"], rows)


def cylinder_envelope() -> str:
    """The envelope log per theta, pooled over its four axial offsets: the paired strike
    against a plain close, Fisher's exact p (docs/results.md)."""
    from catchplan.stats import fisher_p

    by = _rates("cylinder-envelope.jsonl", "theta_deg", "plain")
    rows = []
    for th in sorted({t for t, _ in by}):
        (ks, ns), (kp, np_) = by[(th, 0.0)], by[(th, 1.0)]
        rows.append([f"{th:+g}°".replace("+0°", "0°").replace("-", "−"), f"{ks} / {ns}",
                     f"{kp} / {np_}", p_text(fisher_p(ks, ns, kp, np_))])
    return table(["θ", "paired strike", "plain close", "Fisher's p"], rows)


def cylinder_wide_recheck() -> str:
    """The designed wide strategy against a plain close on fresh seeds at the angles where
    it strikes and the exploration favoured it, per theta and pooled, Fisher's exact p
    (docs/results.md)."""
    from catchplan.stats import fisher_p

    strike = _rates("cylinder-wide-recheck.jsonl", "theta_deg")
    plain = _rates("cylinder-wide-recheck-plain.jsonl", "theta_deg")
    rows, total = [], [[0, 0], [0, 0]]
    for (th,) in sorted(strike):
        got = strike[(th,)], plain[(th,)]
        for t, g in zip(total, got):
            t[0], t[1] = t[0] + g[0], t[1] + g[1]
        rows.append([f"{th:+g}°".replace("-", "−"), *(f"{k} / {n}" for k, n in got),
                     p_text(fisher_p(*got[0], *got[1]))])
    rows.append(["all", *(f"{k} / {n}" for k, n in total), p_text(fisher_p(*total[0], *total[1]))])
    return table(["θ", "strategy (the paired strike)", "plain close", "Fisher's p"], rows)


def cylinder_lean() -> str:
    """Plain closes whose open fingers wait at four leans, per theta: catches, and Fisher's
    exact p of the best lean against the 30 deg of today's plain close (docs/results.md)."""
    from catchplan.stats import fisher_p

    got = _rates("cylinder-lean.jsonl", "theta_deg", "open_lean_deg")
    leans = sorted({lean for _, lean in got})
    rows = []
    for th in sorted({t for t, _ in got}):
        here = {lean: got[(th, lean)] for lean in leans}
        best = max(leans, key=lambda lean: (here[lean][0], -abs(lean - 30.0)))
        p_best = fisher_p(*here[best], *here[30.0]) if best != 30.0 else 1.0
        rows.append([f"{th:+g}°".replace("-", "−"), *(f"{k} / {n}" for k, n in here.values()),
                     f"{best:g}°", p_text(p_best)])
    return table(["θ", *(f"{lean:g}°" for lean in leans), "best", "Fisher's p, best / 30°"],
                 rows)


def cylinder_lean_wide() -> str:
    """Plain closes from the widest leans at |theta| >= 70 deg: catches per theta and lean
    (docs/results.md)."""
    got = _rates("cylinder-lean-wide.jsonl", "theta_deg", "open_lean_deg")
    leans = sorted({lean for _, lean in got})
    rows = [[f"{th:+g}°".replace("-", "−"), *(f"{got[(th, lean)][0]} / {got[(th, lean)][1]}"
                                              for lean in leans)]
            for th in sorted({t for t, _ in got})]
    return table(["θ", *(f"{lean:g}°" for lean in leans)], rows)


def cylinder_lean_recheck() -> str:
    """The leans the exploration favoured, on fresh seeds: catches per theta and lean, and
    Fisher's exact p of each lean against 30 deg (docs/results.md)."""
    from catchplan.stats import fisher_p

    got = _rates("cylinder-lean-recheck.jsonl", "theta_deg", "open_lean_deg")
    leans = sorted({lean for _, lean in got})
    wide = [lean for lean in leans if lean != 30.0]
    rows = []
    for th in sorted({t for t, _ in got}):
        here = {lean: got[(th, lean)] for lean in leans}
        rows.append([f"{th:+g}°".replace("-", "−"), *(f"{k} / {n}" for k, n in here.values()),
                     *(p_text(fisher_p(*here[lean], *here[30.0])) for lean in wide)])
    return table(["θ", *(f"{lean:g}°" for lean in leans),
                  *(f"p, {lean:g}° / 30°" for lean in wide)], rows)


def cylinder_wide_lean() -> str:
    """The design over theta = -80...90 deg that may choose a plain close's lean, per
    theta: its choice and confirmation, the strike-or-plain design's confirmation, and a
    plain close from 30 deg on other seeds with Fisher's exact p against the choice
    (docs/results.md)."""
    from catchplan.stats import fisher_p
    from catchplan.validation import strategy as st

    new = st.read(FIG / "cylinder-wide-lean.toml")
    old = st.read(FIG / "cylinder-wide.toml")
    plain = {**_rates("cylinder-wide-plain.jsonl", "theta_deg"),
             **_rates("cylinder-wide-plain-90.jsonl", "theta_deg")}
    rows, total = [], [[0, 0], [0, 0]]
    for c in new.choices:
        lean = c.fields.get("open_lean_deg", 30.0)
        what = "strike" if c.fields["action"] == "strike" else f"plain, {lean:g}°"
        before = old.choice_at(c.value)
        k, n = c.caught, c.trials - c.unreachable
        ctrl = plain[(c.value,)]
        for t, g in zip(total, ((k, n), ctrl)):
            t[0], t[1] = t[0] + g[0], t[1] + g[1]
        rows.append([f"{c.value:+g}°".replace("-", "−").replace("+0°", "0°"), what,
                     f"{k} / {n}", "—" if before is None else f"{before.caught} / {before.trials}",
                     f"{ctrl[0]} / {ctrl[1]}", p_text(fisher_p(k, n, *ctrl))])
    rows.append(["all", "", f"{total[0][0]} / {total[0][1]}", "",
                 f"{total[1][0]} / {total[1][1]}", p_text(fisher_p(*total[0], *total[1]))])
    return table(["θ", "choice", "confirmed", "strike-or-plain design", "plain close (30°)",
                  "Fisher's p"], rows)


def cylinder_wide_lean_recheck() -> str:
    """The lean design's strategy on fresh seeds where it chose a wide lean, against the
    plain close from 30 deg of the leans' recheck (other seeds), per theta, Fisher's exact p
    (docs/results.md)."""
    from catchplan.stats import fisher_p

    got = _rates("cylinder-wide-lean-recheck.jsonl", "theta_deg", "open_lean_deg")
    plain = _rates("cylinder-lean-recheck.jsonl", "theta_deg", "open_lean_deg")
    rows = []
    for th, lean in sorted(got):
        k, c = got[(th, lean)], plain[(th, 30.0)]
        rows.append([f"{th:+g}°".replace("-", "−"), f"plain, {lean:g}°", f"{k[0]} / {k[1]}",
                     f"{c[0]} / {c[1]}", p_text(fisher_p(*k, *c))])
    return table(["θ", "choice", "strategy", "plain close (30°)", "Fisher's p"], rows)


def _engines_alike(mujoco: str, pybullet: str, keys: tuple[str, ...]) -> str:
    """Two logs of the same trials in MuJoCo and pybullet: per cell (sorted by ``keys``,
    theta first in the row, then the others) each engine's catches and the trials judged
    alike, and in all."""
    got = sweep.compare_logs(_log(mujoco), _log(pybullet))
    rows, total = [], [0, 0, 0, 0]
    for r in sorted(got, key=lambda r: tuple(r[k] for k in keys)):
        k = [r["caught"], r["control_caught"], r["same_verdict"], r["paired"]]
        total = [a + b for a, b in zip(total, k)]
        rows.append([f"{r['theta_deg']:+g}°".replace("-", "−").replace("+0°", "0°"),
                     *(f"{r[key]:g}°" for key in keys if key != "theta_deg"),
                     f"{k[0]} / {k[3]}", f"{k[1]} / {k[3]}", f"{k[2]} of {k[3]}"])
    rows.append(["all", *("" for key in keys if key != "theta_deg"),
                 f"{total[0]} / {total[3]}", f"{total[1]} / {total[3]}",
                 f"{total[2]} of {total[3]} ({100 * total[2] / total[3]:.0f} %)"])
    extra = ["lean" for key in keys if key != "theta_deg"]
    return table(["θ", *extra, "MuJoCo", "pybullet", "judged alike"], rows)


def cylinder_lean_engines() -> str:
    """Plain closes from 30 and 75 deg at +-60 and +-70 deg in pybullet and MuJoCo, ideal
    vision, the same seeds: each engine's catches and the trials judged alike, per cell and
    in all (docs/results.md)."""
    return _engines_alike("cylinder-lean-mujoco.jsonl", "cylinder-lean-ideal.jsonl",
                          ("open_lean_deg", "theta_deg"))


def cylinder_wide_engines() -> str:
    """The wide cylinder strategy's trials in pybullet, with the palm in strips, and in
    MuJoCo (ideal vision, the same seeds): each engine's catches and, per pair, the trials
    judged alike (docs/results.md)."""
    names = {"pybullet": "ideal", "pybullet-tiled": "tiled", "mujoco": "mujoco"}
    logs = {e: _log(f"cylinder-wide-{n}.jsonl") for e, n in names.items()}
    rows = []
    for a, b in (("pybullet", "mujoco"), ("pybullet-tiled", "mujoco"), ("pybullet", "pybullet-tiled")):
        got = sweep.compare_logs(logs[a], logs[b])
        k, n = sum(r["same_verdict"] for r in got), sum(r["paired"] for r in got)
        caught = [sum(ln["record"]["caught"] for ln in logs[e]) for e in (a, b)]
        rows.append([f"`{a}` and `{b}`", f"{caught[0]} and {caught[1]} of {n}",
                     f"{k} of {n} ({100 * k / n:.0f} %)"])
    return table(["engines (ideal vision, the same seeds)", "caught", "judged alike"], rows)


def cylinder_wide_lean_engines() -> str:
    """The lean design's strategy in MuJoCo and pybullet, ideal vision, the same seeds: each
    engine's catches per theta and the trials judged alike, per theta and in all
    (docs/results.md)."""
    return _engines_alike("cylinder-wide-lean-mujoco.jsonl", "cylinder-wide-lean-ideal.jsonl",
                          ("theta_deg",))


def drake_restitution() -> str:
    """Drake's knock against ``compliant`` and ``routh`` with the one restitution and with
    Drake's own at each knock's approach speed, per referee document: the mean and largest
    difference and the cases within 1 deg (docs/engines.md)."""
    doc = json.loads((FIG / "drake-restitution.json").read_text())
    names = {"compliant": "`compliant`, one e", "compliant_drake_e": "`compliant`, Drake's e(v)",
             "routh": "`routh`, one e", "routh_drake_e": "`routh`, Drake's e(v)"}
    rows = []
    for d in doc["documents"]:
        for column, label in names.items():
            s = d["summary"][column]
            rows.append([f"{d['contact_ms']:g} ms, {d['substeps']} steps", label,
                         f"{s['mean_deg']:+.2f}°".replace("-", "−"), f"{s['largest_deg']:.2f}°",
                         f"{s['within_1_deg']} of {s['cases']}"])
    return table(["Drake", "model", "mean, Drake − model", "largest", "within 1°"], rows)


def compliant_friction_time() -> str:
    """Each engine's knocks of the three-engine referee documents against ``compliant``
    with friction that sticks at once and with MuJoCo's friction time constant (the
    contact's time): the mean and largest difference, the cases within 1 and 2 deg
    (docs/engines.md)."""
    from catchplan import ball
    from catchplan.params import load

    import numpy as np

    rows = []
    for name in ("referee-ball-engines.json", "referee-ball-engines-short.json"):
        doc = json.loads((FIG / name).read_text())
        p = load().replace({"contact.duration": doc["params"]["contact.duration"]})
        for engine in ("mujoco", "pybullet", "drake"):
            rs = [r for r in doc["records"]
                  if r["engine"] == engine and r.get("q1_contact_deg") is not None]
            for tf in (0.0, p.contact.duration):
                k = ball.knock(np.radians([r["q1_contact_deg"] for r in rs]),
                               np.array([r["D_cm"] for r in rs]) / 100, p, "compliant",
                               speed=np.array([r["speed_contact_rad_s"] for r in rs]),
                               friction_time=tf)
                err = np.array([r["alpha_meas_deg"] for r in rs]) - np.degrees(k.alpha)
                rows.append([f"{p.contact.duration * 1e3:g} ms", engine,
                             "0 (sticks at once)" if tf == 0 else f"{tf * 1e3:g} ms",
                             f"{err.mean():+.2f}°".replace("-", "−"),
                             f"{np.abs(err).max():.2f}°", f"{(np.abs(err) <= 1).sum()} of {len(rs)}",
                             f"{(np.abs(err) <= 2).sum()} of {len(rs)}"])
    return table(["contact", "engine", "`compliant`'s friction_time", "mean, engine − model",
                  "largest", "within 1°", "within 2°"], rows)


def _rates(log: str, *keys: str) -> dict[tuple, list[int]]:
    """[caught, trials] of a log's cells pooled by the cells' ``keys`` (0 where absent)."""
    out: dict[tuple, list[int]] = {}
    for c in sweep.summarize(_log(log)):
        k = out.setdefault(tuple(c.get(key, 0.0) for key in keys), [0, 0])
        k[0] += c["caught"]
        k[1] += c["trials"]
    return out


def ball_plane() -> str:
    """The padded hand against the rods with 3 mm of scatter in and across the catch plane,
    and under the realistic drop (the padded strategy's confirmation), per D and in all,
    Fisher's exact p of the 3 mm columns (docs/results.md)."""
    from catchplan.stats import fisher_p, wilson

    pad, rod = _rates("ball-pad-3mm.jsonl", "D_cm"), _rates("ball-rod-3mm.jsonl", "D_cm", "whole_hand")
    real_pad = _rates("namiki2004-ball-pad.confirm.jsonl", "D_cm")
    real_rod = _rates("ball-rod-realistic.jsonl", "D_cm", "whole_hand")
    rows, total = [], [[0, 0] for _ in range(4)]
    for D in sorted(d for (d,) in pad):
        got = (pad[(D,)], rod[(D, 0.0)], real_pad[(D,)], real_rod[(D, 0.0)])
        for t, g in zip(total, got):
            t[0], t[1] = t[0] + g[0], t[1] + g[1]
        rows.append([f"{D:g} cm", *(f"{k} / {n}" for k, n in got[:2]),
                     p_text(fisher_p(*got[0], *got[1])), *(f"{k} / {n}" for k, n in got[2:])])
    band = ["{:.2f}–{:.2f}".format(*wilson(*t)) for t in total]
    rows.append(["all", f"{total[0][0]} / {total[0][1]} ({band[0]})",
                 f"{total[1][0]} / {total[1][1]}", p_text(fisher_p(*total[0], *total[1])),
                 f"{total[2][0]} / {total[2][1]} ({band[2]})", f"{total[3][0]} / {total[3][1]}"])
    return table(["D", "pads, 3 mm", "rods, 3 mm", "Fisher's p", "pads, realistic (5 mm)",
                  "rods, realistic"], rows)


def ball_plane_envelope() -> str:
    """The lateral sweeps of both hands, planar and whole hand, summed over D per offset
    (docs/results.md)."""
    logs = {hand: _rates(f"ball-{hand[:3]}-lateral.jsonl", "D_cm", "whole_hand", "drop.lateral")
            for hand in ("pads", "rods")}
    rows = []
    for sigma in sorted({k[2] for k in logs["pads"]}):
        cells = [f"{sigma * 1000:g} mm" if sigma else "0"]
        for hand in ("pads", "rods"):
            for whole in (0.0, 1.0):
                k = [v for key, v in logs[hand].items() if key[1:] == (whole, sigma)]
                cells.append(f"{sum(c for c, _ in k)} / {sum(n for _, n in k)}")
        rows.append(cells)
    return table(["σ across the plane", "pads, planar", "pads, whole hand", "rods, planar",
                  "rods, whole hand"], rows)


def ball_reach_edge() -> str:
    """The knock at the reach edge against ``--no-reach-edge`` at D = 8 cm on the 2 cm pads,
    with 3 mm of scatter in and across the plane and under the realistic drop: caught with
    the 95 % Wilson interval, and Fisher's exact p (docs/results.md)."""
    from catchplan.stats import fisher_p, wilson

    logs = {"3 mm both ways": "ball-pad-reach-edge.jsonl",
            "realistic (5 mm)": "ball-pad-reach-edge-realistic.jsonl"}
    got = {name: _rates(log, "no_reach_edge") for name, log in logs.items()}

    def cell(k: int, n: int) -> str:
        return "{} / {} ({:.2f}–{:.2f})".format(k, n, *wilson(k, n))

    rows = [["reach edge", *(cell(*g[(0.0,)]) for g in got.values())],
            ["`--no-reach-edge`", *(cell(*g[(1.0,)]) for g in got.values())],
            ["Fisher's p", *(p_text(fisher_p(*g[(0.0,)], *g[(1.0,)])) for g in got.values())]]
    return table(["D = 8 cm, 2 cm pads", *logs], rows)


TABLES = {"ball-controls": ball_controls, "free-base": free_base, "ball-strategy": ball_strategy,
          "ball-alpha-bands": ball_alpha_bands, "cylinder-theta": cylinder_theta,
          "cylinder-controls": cylinder_controls, "referee-steps": referee_steps,
          "ball-knock": ball_knock, "ball-knock-finger": ball_knock_finger,
          "ball-knock-fine": ball_knock_fine, "ball-knock-fine-summary": ball_knock_fine_summary,
          "referee-fine": referee_fine,
          "referee-fine-steps": referee_fine_steps,
          "referee-finger": referee_finger, "engines-ball": engines_ball,
          "cylinder-referee": cylinder_referee, "model-default": model_default,
          "referee-experiments": referee_experiments,
          "referee-steps-signed": referee_steps_signed, "referee-compliant": referee_compliant,
          "cylinder-catch-strikes": cylinder_catch_strikes,
          "cylinder-stagger-gain": cylinder_stagger_gain,
          "cylinder-cascade-gain": cylinder_cascade_gain,
          "cylinder-theta-models": cylinder_theta_models, "referee-phases": referee_phases,
          "cylinder-fine-strikes": cylinder_fine_strikes,
          "cylinder-fine-sample": cylinder_fine_sample,
          "cylinder-landing": cylinder_landing, "engines-agreement": engines_agreement,
          "engines-knock": engines_knock, "engines-models": engines_models,
          "engines-cases": engines_cases, "engines-agreement-drake": engines_agreement_drake,
          "cylinder-envelope": cylinder_envelope, "ball-plane": ball_plane,
          "ball-reach-edge": ball_reach_edge,
          "ball-plane-envelope": ball_plane_envelope,
          "cylinder-wide-recheck": cylinder_wide_recheck,
          "cylinder-wide-engines": cylinder_wide_engines,
          "cylinder-lean": cylinder_lean,
          "cylinder-lean-recheck": cylinder_lean_recheck,
          "cylinder-lean-wide": cylinder_lean_wide,
          "cylinder-wide-lean": cylinder_wide_lean,
          "cylinder-wide-lean-recheck": cylinder_wide_lean_recheck,
          "cylinder-wide-lean-engines": cylinder_wide_lean_engines,
          "drake-restitution": drake_restitution,
          "compliant-friction-time": compliant_friction_time,
          "cylinder-lean-engines": cylinder_lean_engines,
          "engines-cylinder-omega": engines_cylinder_omega}


def main(names) -> None:
    for n in names or TABLES:
        print(f"<!-- {n} -->\n{TABLES[n]()}\n")


if __name__ == "__main__":
    main(sys.argv[1:])
