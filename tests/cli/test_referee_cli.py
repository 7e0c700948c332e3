"""``catchplan referee``: the action alone in each engine, every model's error, the spread;
``plot referee`` draws it; ``validate --engine mujoco`` runs the whole catch."""

from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

from catchplan import stats
from catchplan.ball import BALL_MODELS, DEFAULT_BALL_MODEL
from catchplan.validation import referee

from ._helpers import run


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


@pytest.fixture(scope="module")
def ball_doc(runner):
    r = run(runner, "referee", "--D", "3,6", "--alpha", "-10,0", "--format", "json")
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def test_a_record_per_case_and_engine_with_every_models_prediction(ball_doc):
    recs = ball_doc["records"]
    assert [(r["engine"], r["D_cm"], r["alpha_d_deg"]) for r in recs] == [
        (e, D, a) for D in (3.0, 6.0) for a in (-10.0, 0.0) for e in ("pybullet", "mujoco")]
    for r in recs:
        assert set(r["alpha_at_contact_deg"]) == set(BALL_MODELS.names())
        for m, pred in r["alpha_at_contact_deg"].items():
            assert r["error"][m] == pytest.approx(r["alpha_meas_deg"] - pred, abs=1e-6)
        # the knock happened where it was planned: near q1d, at the finger's speed
        assert abs(r["q1_contact_deg"] - r["q1d_deg"]) < 2.0
    assert ball_doc["overrides"] == referee.OVERRIDES


def test_the_spread_is_the_engines_difference(ball_doc):
    by = {(r["D_cm"], r["alpha_d_deg"], r["engine"]): r["alpha_meas_deg"]
          for r in ball_doc["records"]}
    for c in ball_doc["cases"]:
        a, b = (by[(c["D_cm"], c["alpha_d_deg"], e)] for e in ("pybullet", "mujoco"))
        assert c["spread"] == pytest.approx(abs(a - b), abs=1e-9)


def test_the_pybullet_case_is_the_catchs_knock(runner):
    """The referee's pybullet row is the knock a catch with ideal vision and no scatter
    makes (the same controller): its U_alpha equals the full episode's to 1e-6 deg."""
    from catchplan import params
    from catchplan.validation.targets.ball import BallTrial, run_ball

    p = referee.referee_params(params.load())
    rec = run_ball(p, BallTrial(D=0.05, alpha_d=math.radians(-5), vision="ideal")).to_json()
    row = referee.run_case(params.load(), "ball", 0.05, "pybullet", "routh", {"alpha": -5.0})
    assert row["alpha_meas_deg"] == pytest.approx(rec["alpha_meas_deg"], abs=1e-6)


def test_the_cylinder_case_reports_omega_in_percent(runner):
    r = run(runner, "referee", "--target", "cylinder", "--theta", "10,40", "--format", "json")
    assert r.exit_code == 0, r.output
    recs = json.loads(r.stdout)["records"]
    at40 = [x for x in recs if x["theta_deg"] == 40.0]
    assert len(at40) == 2 and all(x["omega_meas_rad_s"] > 0 for x in at40)
    for x in at40:
        for m, pred in x["omega_at_contact_rad_s"].items():
            assert x["error"][m] == pytest.approx(
                100 * (x["omega_meas_rad_s"] - pred) / x["omega_meas_rad_s"], abs=1e-6)
        assert len(x["contact_elevation_deg"]) == 2  # each strike's, where it touched
    # at the contact that happened (its elevation too) the default is within the 10 % criterion
    (bullet,) = [x for x in at40 if x["engine"] == "pybullet"]
    assert abs(bullet["error"]["coulomb"]) <= 10.0
    # at the grasp tolerance the strike is called off, in both engines
    at10 = [x for x in recs if x["theta_deg"] == 10.0]
    assert all(x["omega_meas_rad_s"] is None and "no turn needed" in x["reason"] for x in at10)


def test_plot_referee_draws_the_documents(runner, ball_doc, tmp_path):
    a = tmp_path / "a.json"
    a.write_text(json.dumps(ball_doc))
    out = tmp_path / "r.png"
    r = run(runner, "plot", "referee", str(a), str(a), "-o", str(out))
    assert r.exit_code == 0, r.output
    assert out.stat().st_size > 10_000
    notes = tmp_path / "notes.json"
    notes.write_text("{}")
    r = run(runner, "plot", "referee", str(notes), "-o", str(out))
    assert r.exit_code == 2 and "is not a `catchplan referee --format json`" in r.stderr


def test_summary_is_every_models_error_over_the_documents_cases(runner, ball_doc, tmp_path):
    """``--summary`` recomputes, from a saved document, each engine's per-model error
    statistics from the records' own errors; the document says the step it ran at."""
    assert ball_doc["substeps"] is None  # each engine's default
    a = tmp_path / "a.json"
    a.write_text(json.dumps(ball_doc))
    r = run(runner, "referee", "--summary", str(a), "--format", "json")
    assert r.exit_code == 0, r.output
    (summary,) = json.loads(r.stdout)["summaries"]
    got = {(m["engine"], m["model"]): m for m in summary["models"]}
    assert set(got) == {(e, m) for e in ("pybullet", "mujoco") for m in BALL_MODELS.names()}
    for (e, m), row in got.items():
        errs = [x["error"][m] for x in ball_doc["records"] if x["engine"] == e]
        assert row["cases"] == len(errs) == 4
        assert row["max_abs_err"] == pytest.approx(max(map(abs, errs)))
        assert row["mean_err"] == pytest.approx(sum(errs) / 4)
        assert row["within"] == sum(abs(x) <= 1.0 for x in errs)
        ref = [x["error"][DEFAULT_BALL_MODEL] for x in ball_doc["records"] if x["engine"] == e]
        closer = sum(abs(a) < abs(b) for a, b in zip(errs, ref))
        farther = sum(abs(a) > abs(b) for a, b in zip(errs, ref))
        assert row["closer"] == f"{closer}/{closer + farther}"
        if m != DEFAULT_BALL_MODEL:
            assert row["sign_p"] == pytest.approx(stats.sign_test(closer, farther))
    text = run(runner, "referee", "--summary", str(a), "--summary", str(a)).stdout
    assert text.count("every model's error") == 2 and "routh" in text
    for bad in (tmp_path / "missing.json", tmp_path / "notes.json"):
        if bad.name == "notes.json":
            bad.write_text('{"rows": []}')
        r = run(runner, "referee", "--summary", str(bad))
        assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr


def _inside_by_hand(records: list, margin: float) -> dict:
    """Per case and model, from each engine's measurement and the model's prediction at that
    engine's contact: is the model's worst error within the engines' range + ``margin``?"""
    out = {}
    for key in {(r["D_cm"], r["alpha_d_deg"]) for r in records}:
        rows = [r for r in records if (r["D_cm"], r["alpha_d_deg"]) == key]
        meas = [r["alpha_meas_deg"] for r in rows]
        if None in meas:  # out of reach: nothing measured, no spread
            continue
        for m in rows[0]["alpha_at_contact_deg"]:
            worst = max(abs(r["alpha_meas_deg"] - r["alpha_at_contact_deg"][m]) for r in rows)
            out[key + (m,)] = worst <= max(meas) - min(meas) + margin
    return out


def test_cases_says_which_model_lies_within_the_engines_spread(runner, tmp_path):
    """``--summary DOC --cases``: the spread test per case, recomputed here from the records'
    measurements and predictions; on the committed document it separates the models (the
    test can fail: ``paper`` is within at none of the cases)."""
    from pathlib import Path

    doc_path = Path(__file__).parents[2] / "figures" / "referee-ball.json"
    doc = json.loads(doc_path.read_text())
    r = run(runner, "referee", "--summary", str(doc_path), "--cases", "--format", "json")
    assert r.exit_code == 0, r.output
    (summary,) = json.loads(r.stdout)["summaries"]
    want = _inside_by_hand(doc["records"], 0.5)
    got = {(c["D_cm"], c["alpha_d_deg"], m): ok for c in summary["cases"]
           for m, ok in c["within_spread"].items() if ok is not None}
    assert got == want
    counts = summary["within_spread"]
    for m, c in counts.items():
        assert c == {"cases": 39, "within": sum(v for k, v in want.items() if k[2] == m)}
    assert counts["paper"]["within"] == 0 < counts[DEFAULT_BALL_MODEL]["within"]
    text = run(runner, "referee", "--summary", str(doc_path), "--cases").stdout
    assert f"{DEFAULT_BALL_MODEL} {counts[DEFAULT_BALL_MODEL]['within']}/39" in text
    bad = run(runner, "referee", "--cases")
    assert bad.exit_code == 2 and "--summary" in bad.stderr.strip()


def test_a_document_at_another_step_says_so(runner):
    r = run(runner, "referee", "--D", "6", "--alpha", "0", "--engine", "pybullet",
            "--substeps", "16", "--format", "json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["substeps"] == 16
    from catchplan.outputs import plots

    assert "16 substeps" in plots.referee_label(doc)


def test_validate_runs_the_whole_catch_in_mujoco(runner):
    r = run(runner, "validate", "--D", "5", "--engine", "mujoco", "--vision", "ideal",
            "--format", "json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["engine"] == "mujoco" and len(doc["records"]) == 1
    rec = doc["records"][0]
    assert rec["alpha_meas_deg"] is not None and rec["reason"] != "not finished"


def test_hand_writes_the_same_hand_as_mjcf(runner, tmp_path):
    """`hand --mjcf` writes a model MuJoCo loads: the eight joints in the URDF's order and
    the mass matrix of the world's hand."""
    import mujoco
    import numpy as np

    from catchplan import params
    from catchplan.validation import hand as H
    from catchplan.validation.engines.bullet_world import BulletWorld

    path = tmp_path / "hand.xml"
    r = run(runner, "hand", "--mjcf", str(path))
    assert r.exit_code == 0, r.output
    m = mujoco.MjModel.from_xml_path(str(path))
    assert [m.joint(i).name for i in range(m.njnt)] == list(H.JOINTS)
    d = mujoco.MjData(m)
    d.qpos[:] = np.linspace(-1.0, 1.0, m.nq)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    try:
        mujoco.mj_fullM(m, d, M)
    except TypeError:
        mujoco.mj_fullM(m, M, d.qM)
    with BulletWorld(params.load()) as b:
        Mb = b.mass_matrix(np.linspace(-1.0, 1.0, m.nq))
    assert np.abs(M - Mb).max() <= 1e-9 * np.abs(Mb).max()


def test_phase_height_moves_the_touch_by_a_share_of_one_step():
    """k / N of the distance the target falls in one step at sqrt(2 g h), the step the
    engine's (16 sub-steps: 62.5 us) or the one given."""
    from catchplan import params

    p = params.load()
    v = math.sqrt(2 * params.GRAVITY * p.drop.height)
    assert referee.phase_height(p, "pybullet", 0.0) == p.drop.height
    assert referee.phase_height(p, "pybullet", 0.5) == pytest.approx(
        p.drop.height + 0.5 * v * 62.5e-6, rel=1e-12)
    assert referee.phase_height(p, "mujoco", 0.25, substeps=32) == pytest.approx(
        p.drop.height + 0.25 * v * 1e-3 / 32, rel=1e-12)
    with pytest.raises(ValueError):
        referee.run(p, "ball", [0.05], ["pybullet"], "routh", phases=0)


def test_phases_run_each_case_at_each_touch_phase(runner):
    """``--phases 2``: a row per phase; phase 0 is the single run's case to the bit, and
    the case's measured values are the engine's list over the phases."""
    args = ("referee", "--target", "cylinder", "--theta", "40", "--engine", "pybullet",
            "--format", "json")
    one = json.loads(run(runner, *args).stdout)
    two = json.loads(run(runner, *args, "--phases", "2").stdout)
    assert "phases" not in one and two["phases"] == 2
    assert [r["phase"] for r in two["records"]] == [0.0, 0.5]
    assert {k: v for k, v in two["records"][0].items() if k != "phase"} == one["records"][0]
    (case,) = two["cases"]
    assert case["measured"]["pybullet"] == [r["omega_meas_rad_s"] for r in two["records"]]
    assert case["spread"] is None  # one engine: no spread (NaN, null in JSON), whatever its phases
    for bad in (("--phases", "0"), ("--phases", "2", "--summary", "figures/referee-ball.json")):
        r = run(runner, "referee", *bad)
        assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr


@pytest.mark.parametrize("name, n", [("referee-cylinder-phases.json", 4),
                                     ("referee-ball-phases.json", 39)])
def test_the_committed_phase_documents_cases_by_hand(runner, name, n):
    """The spread test over every engine and phase of a case, recomputed from the records
    (the ball in degrees, the cylinder in % of the mean measured omega); it separates the
    models (``paper`` misses cases in both)."""
    from pathlib import Path

    doc_path = Path(__file__).parents[2] / "figures" / name
    doc = json.loads(doc_path.read_text())
    assert doc["phases"] == 4
    r = run(runner, "referee", "--summary", str(doc_path), "--cases", "--format", "json")
    assert r.exit_code == 0, r.output
    (summary,) = json.loads(r.stdout)["summaries"]
    target = doc["target"]
    rs = referee.spec(target)
    keys = list(rs.case)
    want = {}
    for key in {tuple(x[k] for k in keys) for x in doc["records"]}:
        rows = [x for x in doc["records"] if tuple(x[k] for k in keys) == key]
        meas = [x[rs.measured] for x in rows]
        if None in meas:
            continue
        s = max(meas) - min(meas)
        if rs.relative:
            s = 100 * s / abs(sum(meas) / len(meas))
        for m in rows[0][rs.predicted]:
            worst = max(abs(referee.error(rs, x[rs.measured], x[rs.predicted][m])) for x in rows)
            want[key + (m,)] = worst <= s + rs.spread_margin
    got = {tuple(c[k] for k in keys) + (m,): ok for c in summary["cases"]
           for m, ok in c["within_spread"].items() if ok is not None}
    assert got == want
    counts = summary["within_spread"]
    assert all(c["cases"] == n for c in counts.values())
    assert counts["paper"]["within"] < n
    # the text table gives each engine's range over the phases
    text = run(runner, "referee", "--summary", str(doc_path), "--cases").stdout
    c = summary["cases"][-1]
    lo, hi = min(c["measured"]["mujoco"]), max(c["measured"]["mujoco"])
    assert f"{lo:.2f}..{hi:.2f}" in text


def test_plot_referee_draws_a_phased_document_as_its_mean_and_every_phase():
    """A case run at several touch phases: a line through the phases' mean error per case
    and an open mark per phase; the panel's title says how many phases."""
    from pathlib import Path

    import matplotlib.pyplot as plt

    from catchplan.outputs import plots

    doc = json.loads((Path(__file__).parents[2] / "figures" /
                      "referee-cylinder-phases.json").read_text())
    layout = referee.spec("cylinder").layout()
    fig = plots.fig_referee([(plots.referee_label(doc), doc)], layout, "staggered")
    (ax,) = fig.axes
    assert ax.get_title().endswith("4 touch phases")
    for engine in ("pybullet", "mujoco"):
        rows = [r for r in doc["records"] if r["engine"] == engine
                and r["error"].get("staggered") is not None]
        (mean,) = [ln for ln in ax.get_lines() if ln.get_label().startswith(engine)]
        cases = sorted({r["theta_deg"] for r in rows})
        assert list(mean.get_xdata()) == cases
        want = [sum(r["error"]["staggered"] for r in rows if r["theta_deg"] == th) / 4
                for th in cases]
        assert list(mean.get_ydata()) == pytest.approx(want, rel=1e-12)
        marks = [ln for ln in ax.get_lines() if ln.get_label().startswith("_")
                 and ln.get_color() == mean.get_color() and ln.get_linestyle() == "None"
                 and sorted(ln.get_ydata()) == sorted(r["error"]["staggered"] for r in rows)]
        assert marks
    plt.close(fig)
