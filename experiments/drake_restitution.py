"""Probe: what moves Drake's knock off ``compliant`` -- Hunt and Crossley's restitution.

Drake's point contact is Hunt and Crossley's, :math:`f_n = k x (1 + d \\dot x)`, with d
calibrated so that a drop on the hand at the drop's impact speed (4.43 m/s) rebounds with
``contact.e``. Its restitution then falls with the impact speed (the calibration's own
report: 0.77 at half the speed, 0.58 at twice). A knock meets the fingertip at the
relative normal speed of the ball and the rising tip, which runs with the contact angle and
so with alpha_d: about 3 m/s at alpha_d = -30 deg, 5 m/s at +20 deg. ``compliant`` holds
one e (Kelvin and Voigt's law, calibrated to ``contact.e`` for its contact time) whatever
the speed.

For every Drake knock of the referee documents named, this reads the finger as it met the
ball (root angle and speed), takes ``compliant``'s normal approach speed there, measures
the restitution Drake's own calibrated pair gives at that speed (its drop test, at the
document's step and contact time), and evaluates ``compliant`` -- and ``routh`` -- again
with that e. Nothing else changes: the geometry, the finger's dynamics, the contact time.
The control is MuJoCo's calibrated pair at the same speeds: a linear spring-damper, it
keeps one e.

Found (``figures/drake-restitution.json``): with Drake's e at each knock's speed,
``compliant`` meets Drake within 1 deg at every one of the 39 cases in each document
(1 ms at 32 and 128 steps, 0.25 ms), largest 0.65 deg; with the one e, 37, 28 and 38 of
39, largest 2.22 deg. The slope in alpha_d that ``compliant`` left is the restitution's
speed dependence, not the contact's duration.

Usage, from the repository root with the project and its drake extra installed::

    python experiments/drake_restitution.py figures/referee-ball-engines.json \\
        figures/referee-ball-engines-short.json figures/referee-ball-drake-128.json \\
        --out figures/drake-restitution.json

It prints a summary per document and writes every case to ``--out`` (with ``--plot PNG``,
the errors per case and Drake's restitution against the approach speed); it changes
nothing in the package. ``--plot PNG --from DOC`` draws a written document again.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels

from catchplan import ball
from catchplan import params as params_mod
from catchplan.validation.engines import drake_world
from catchplan.validation.engines.world import TICK

import numpy as np  # noqa: E402  (after catchplan)

#: The models evaluated again with Drake's restitution at each knock's speed.
MODELS = ("compliant", "routh")


def setup(doc: dict) -> tuple[params_mod.Params, int]:
    """The parameters and Drake's steps a tick of a referee document (its preset, its
    contact time, its ``--substeps`` or Drake's default for that contact)."""
    p = params_mod.load(doc.get("preset", "namiki2004")).replace(
        {"contact.duration": doc["params"]["contact.duration"]})
    substeps = doc.get("substeps") or drake_world.DrakeWorld.default_substeps(p)
    return p, int(substeps)


def restitution_at(p: params_mod.Params, substeps: int, speed: float) -> float:
    """The restitution of Drake's calibrated ball pair (``p``'s e, mu, mass, contact time,
    calibrated at the drop's impact speed) in a drop at ``speed`` [m/s], at steps of one
    tick over ``substeps``: the mean over onset phases."""
    dt = TICK / substeps
    pc = drake_world.pair_contact(p.contact.e, p.contact.mu, p.ball.mass, p.contact.duration,
                                  p.drop.speed, dt)
    return drake_world.drop_restitution(pc, dt, speed=speed)[0]


def mujoco_restitution_at(p: params_mod.Params, speed: float) -> float:
    """The restitution of MuJoCo's calibrated ball pair (its default steps for ``p``) in a
    drop at ``speed`` [m/s]: the control, a linear spring-damper, which keeps one e."""
    from catchplan.validation.engines import mujoco_world as mw

    solver = mw.Solver.of(p, TICK / mw.MujocoWorld.default_substeps(p))
    pc = mw.pair_contact(p.contact.e, p.contact.mu, solver, p.contact.duration)
    return mw.drop_restitution(pc.stiffness, pc.damping, solver.for_contact(p.contact.duration),
                               speed=speed)[0]


def case(p: params_mod.Params, substeps: int, rec: dict) -> dict:
    """One Drake knock of a referee document: the approach speed, Drake's e there, and
    each model's U_alpha with the one e and with that e [deg]."""
    q1, D = math.radians(rec["q1_contact_deg"]), rec["D_cm"] / 100.0
    w = rec["speed_contact_rad_s"]
    v = float(ball.knock(q1, D, p, "compliant", speed=w).approach_speed)
    e = restitution_at(p, substeps, round(v, 3))
    row = {"D_cm": rec["D_cm"], "alpha_d_deg": rec["alpha_d_deg"],
           "alpha_meas_deg": rec["alpha_meas_deg"], "approach_speed_m_s": round(v, 6),
           "drake_e": round(e, 6),
           "mujoco_e": round(mujoco_restitution_at(p, round(v, 3)), 6)}
    for name in MODELS:
        one = float(ball.knock(q1, D, p, name, speed=w).alpha)
        at_v = float(ball.knock(q1, D, p, name, speed=w, e=e).alpha)
        row[name] = round(math.degrees(one), 6)
        row[f"{name}_drake_e"] = round(math.degrees(at_v), 6)
    return row


def summary(rows: list[dict], column: str) -> dict:
    """Drake's measured U_alpha minus a model column over ``rows``: mean, largest |.|, and
    the cases within 1 deg."""
    err = np.array([r["alpha_meas_deg"] - r[column] for r in rows])
    return {"mean_deg": round(float(err.mean()), 3), "largest_deg": round(float(np.abs(err).max()), 3),
            "within_1_deg": int((np.abs(err) <= 1.0).sum()), "cases": len(rows)}


def document(path: Path) -> dict:
    """Every Drake knock of the referee document at ``path``, with the summaries."""
    doc = json.loads(path.read_text())
    p, substeps = setup(doc)
    rows = [case(p, substeps, r) for r in doc["records"]
            if r["engine"] == "drake" and r.get("q1_contact_deg") is not None]
    columns = [c for name in MODELS for c in (name, f"{name}_drake_e")]
    return {"document": path.as_posix(), "contact_ms": p.contact.duration * 1e3,
            "substeps": substeps, "summary": {c: summary(rows, c) for c in columns},
            "cases": rows}


#: The two ``compliant`` columns drawn: (column, colour index, marker, label).
DRAWN = (("compliant", 1, "o", "compliant, one e (contact.e)"),
         ("compliant_drake_e", 0, "s", "compliant, Drake's e at the knock's approach speed"))


def plot(docs: list[dict], path: Path) -> None:
    """Drake's U_alpha minus ``compliant``'s per case against alpha_d, a panel per
    document, and Drake's restitution against the approach speed."""
    from catchplan.outputs.figstyle import colour, rc

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(rc())
    fig, axes = plt.subplots(1, len(docs) + 1, figsize=(3.4 * (len(docs) + 1), 3.6),
                             layout="constrained")
    for ax, d in zip(axes, docs):
        ax.axhspan(-1.0, 1.0, color="0.92", zorder=0)
        ax.axhline(0.0, color="0.6", lw=0.8)
        for column, c, marker, label in DRAWN:
            x = [r["alpha_d_deg"] for r in d["cases"]]
            y = [r["alpha_meas_deg"] - r[column] for r in d["cases"]]
            ax.scatter(x, y, s=14, marker=marker, color=colour(c), label=label, zorder=3)
        ax.set_title(f"{d['contact_ms']:g} ms contacts, {d['substeps']} steps a tick")
        ax.set_xlabel(r"$\alpha_d$ [°]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(r"Drake's $U_\alpha$ − the model's [°]")
    e_ax = axes[-1]
    for i, d in enumerate(docs):
        e_ax.scatter([r["approach_speed_m_s"] for r in d["cases"]], [r["drake_e"] for r in d["cases"]],
                     s=10, color=colour(i + 2), label=f"Drake, {d['contact_ms']:g} ms, {d['substeps']} steps")
    d = docs[0]
    e_ax.scatter([r["approach_speed_m_s"] for r in d["cases"]], [r["mujoco_e"] for r in d["cases"]],
                 s=10, marker="x", color=colour(6), label=f"MuJoCo, {d['contact_ms']:g} ms (control)")
    e_ax.set_xlabel("approach speed at the knock [m/s]")
    e_ax.set_ylabel("restitution $e$ of a drop at that speed")
    e_ax.set_title("Hunt and Crossley's $e$ falls with the speed")
    e_ax.grid(alpha=0.3)
    e_ax.legend(fontsize=7)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=2)
    fig.suptitle("Drake's knock against compliant, 39 cases a panel (grey: within 1°)")
    fig.savefig(path, dpi=110, metadata={"Software": None})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("documents", type=Path, nargs="*", help="referee documents with Drake")
    ap.add_argument("--out", type=Path, help="the document to write")
    ap.add_argument("--plot", type=Path, help="the figure to draw")
    ap.add_argument("--from", dest="source", type=Path, help="draw this written document")
    a = ap.parse_args(argv)
    if a.source is not None:
        if a.plot is None:
            ap.error("--from needs --plot")
        plot(json.loads(a.source.read_text())["documents"], a.plot)
        return 0
    if not a.documents or a.out is None:
        ap.error("give referee documents and --out (or --from DOC --plot PNG)")
    docs = [document(path) for path in a.documents]
    for d in docs:
        print(f"{d['document']}: {d['contact_ms']:g} ms, {d['substeps']} steps a tick")
        for c, s in d["summary"].items():
            print(f"  {c:18s} Drake - model: mean {s['mean_deg']:+.2f} deg, largest "
                  f"{s['largest_deg']:.2f}, within 1 deg {s['within_1_deg']} of {s['cases']}")
    out = {"command": "python experiments/drake_restitution.py " + " ".join(sys.argv[1:]),
           "documents": docs}
    a.out.write_text(json.dumps(out, indent=1) + "\n")
    if a.plot is not None:
        plot(docs, a.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
