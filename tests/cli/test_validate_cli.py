"""``catchplan validate`` and ``catchplan hand`` on the command line."""

import xml.etree.ElementTree as ET

import pytest
from click.testing import CliRunner

from catchplan.cylinder import CYLINDER_MODELS

from ._helpers import assert_bad_input, run


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


@pytest.mark.parametrize("args,fragment", [
    (["validate", "--target", "cylinder", "--theta=-90"], "valid range (-90, 90]"),
    (["validate", "--target", "cylinder", "--theta", "x"], "is not a number"),
    (["validate", "--target", "cylinder", "--D", "4"], "--D is for --target ball"),
    (["validate", "--target", "cylinder", "--alpha", "10"], "--alpha is for --target ball"),
    (["validate", "--target", "cylinder", "--model", "paper-ball"], "Invalid value"),
    (["validate", "--target", "cylinder", "--plain", "--strike-offset-ms", "3"],
     "exclude each other"),
    (["validate", "--target", "cylinder", "--strike-offset-ms", "nan"], "out of range"),
    (["validate", "--theta", "50"], "--theta is for --target cylinder"),
    (["validate", "--model", "push"], "is a cylinder model"),
    (["validate", "--D", "0"], "--D=0 is out of range"),
    (["validate", "--D", "abc"], "is not a number"),
    (["validate", "--alpha", "200"], "--alpha=200 is out of range"),
    (["validate", "--q1d", "400"], "--q1d=400 is out of range"),
    (["validate", "--q1d", "-40", "--passive"], "exclude each other"),
    (["validate", "--q1d-offset", "20", "--passive"], "exclude each other"),
    (["validate", "--no-reach-edge", "--passive"], "a control of the planned knock"),
    (["validate", "--no-reach-edge", "--q1d", "-80"], "a control of the planned knock"),
    (["validate", "--target", "cylinder", "--no-reach-edge"], "is for --target ball"),
    (["sweep", "--D", "8", "--vary", "no_reach_edge=2", "--out", "x.jsonl"],
     "a switch, 0 (off) or 1 (on)"),
    (["sweep", "--D", "8", "--vary", "no_reach_edge=0:1:1", "--vary", "passive=0:1:1",
      "--out", "x.jsonl"], "no knock at the reach edge"),
    (["validate", "--q1d-offset", "120"], "--q1d-offset=120 is out of range"),
    (["validate", "--trials", "0"], "--trials"),
    (["validate", "--vision", "magic"], "'magic' is not one of"),
    (["validate", "--D", "8", "--alpha", "-60", "--vision", "ideal"], "unreachable at D=8 cm"),
    (["validate", "--set", "contact.e=2"], "contact.e=2 is out of range"),
    (["hand", "--urdf", "/nonexistent/dir/hand.urdf"], "does not exist"),
    (["sweep", "--D", "6"], "give --out"),
    (["sweep", "--out", "x.jsonl", "--vary", "nosuch.key=1:2:1"], "unknown key 'nosuch.key'"),
    (["sweep", "--out", "x.jsonl", "--vary", "vision.noise_px"], "not KEY=a:b:s"),
    (["sweep", "--out", "x.jsonl", "--vary", "vision.noise_px=-1"], "vision.noise_px=-1 is out of range"),
    (["sweep", "--out", "/nonexistent/dir/x.jsonl"], "does not exist"),
    (["sweep", "--summary", "/nonexistent.jsonl"], "does not exist"),
    (["sweep", "--summary", "NOT_A_LOG"], "line 1 is not a finished trial"),
    (["plot", "success-map", "NOT_A_LOG"], "line 1 is not a finished trial"),
    (["plot", "success-map", "figures/cylinder-axial.jsonl", "--panel", "nope"],
     "'nope' is not varied in the log (it varies plain, drop.axial)"),
    (["plot", "success-map", "figures/cylinder-axial.jsonl", "--y", "drop.axial",
      "--panel", "drop.axial"], "'drop.axial' is not varied in the log (it varies plain)"),
    (["plot", "success-map", "figures/cylinder-axial.jsonl"], "choose one with --y"),
    (["validate", "--replay", "NOT_A_LOG", "--line", "1"], "line 1 is not a finished trial"),
    (["sweep", "--target", "cylinder", "--D", "4", "--out", "x.jsonl"], "--D is for --target ball"),
    (["sweep", "--theta", "50", "--out", "x.jsonl"], "--theta is for --target cylinder"),
    (["sweep", "--target", "cylinder", "--vary", "q1d_offset=0:1:1", "--out", "x.jsonl"],
     "not a quantity of the cylinder catch"),
    (["sweep", "--target", "cylinder", "--theta", "95", "--out", "x.jsonl"], "--theta=95 is out of range"),
    (["sweep", "--model", "push", "--out", "x.jsonl"], "is a cylinder model"),
])
def test_bad_input_is_one_line_and_status_2(runner, args, fragment, tmp_path, monkeypatch):
    # in a scratch folder: a case that is wrongly accepted must not write into the checkout
    monkeypatch.chdir(tmp_path)
    not_a_log = tmp_path / "not-a-log.jsonl"
    not_a_log.write_text('{"a": 1}\n')
    args = [str(not_a_log) if a == "NOT_A_LOG" else a for a in args]
    assert_bad_input(run(runner, *args), fragment)


def test_hand_writes_a_urdf_with_eight_joints(runner, tmp_path):
    path = tmp_path / "hand.urdf"
    r = run(runner, "hand", "--urdf", str(path), "--set", "finger.l1=0.07")
    assert r.exit_code == 0, r.output
    root = ET.parse(path).getroot()
    joints = [j for j in root.iter("joint") if j.get("type") == "revolute"]
    assert len(joints) == 8
    link1 = [lk for lk in root.iter("link") if lk.get("name") == "R_link1"][0]
    assert float(link1.find("collision/geometry/capsule").get("length")) == pytest.approx(0.07)
    assert "R_root" in r.stdout


def test_hand_json(runner):
    import json

    r = run(runner, "hand", "--format", "json")
    doc = json.loads(r.stdout)
    assert len(doc["rows"]) == 8 and 0.09 < doc["hand"]["full_torque_close_180_s"] < 0.12


def test_validate_text_and_frames(runner, tmp_path):
    r = run(runner, "validate", "--D", "6", "--vision", "ideal", "--frames", str(tmp_path))
    assert r.exit_code == 0, r.output
    assert "per D" in r.stdout and "Wilson" in r.stdout
    pngs = list(tmp_path.glob("*.png"))
    assert len(pngs) == 1 and pngs[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_validate_csv_has_a_row_per_trial(runner):
    r = run(runner, "validate", "--D", "6,8", "--vision", "ideal", "--format", "csv")
    assert r.exit_code == 0, r.output
    lines = r.stdout.strip().splitlines()
    assert lines[0].startswith("D_cm,seed,caught") and len(lines) == 3


def test_validate_cylinder_json_and_frames(runner, tmp_path):
    import json

    r = run(runner, "validate", "--target", "cylinder", "--theta", "50", "--format", "json",
            "--frames", str(tmp_path))
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    rec = doc["records"][0]
    assert rec["theta_deg"] == pytest.approx(50.0)
    assert set(rec["omega_pred_rad_s"]) == set(CYLINDER_MODELS.names())
    assert rec["omega_meas_rad_s"] is not None and isinstance(rec["caught"], bool)
    assert doc["cells"][0]["trials"] == 1 and "grasp orientation" in doc["rule"]
    # the summary counts what the records say, as each cell does (it once read 0 rested)
    for key in ("caught", "rests", "held_inverted"):
        assert doc["summary"][key] == doc["cells"][0][key] == int(rec[key])
    pngs = list(tmp_path.glob("cylinder-theta50-seed0.png"))
    assert len(pngs) == 1 and pngs[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_trajectory_writes_a_png(runner, tmp_path):
    out = tmp_path / "traj.png"
    r = run(runner, "plot", "trajectory", "--D", "6", "--simulator", "-o", str(out))
    assert r.exit_code == 0, r.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_trajectory_with_nothing_reachable_is_an_error(runner, tmp_path):
    r = run(runner, "plot", "trajectory", "--D", "8", "--alpha", "-60", "--simulator",
            "-o", str(tmp_path / "t.png"))
    assert r.exit_code == 2 and "no alpha_d" in r.stderr
    assert not (tmp_path / "t.png").exists()


def test_gui_without_a_display_is_bad_input(runner, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert_bad_input(run(runner, "validate", "--gui"), "--gui needs a display")


def test_table_sensitivity_json(runner):
    import json

    r = run(runner, "table", "--D", "4", "--alpha", "0", "--sensitivity", "--format", "json")
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)["rows"]
    keys = {row["key"] for row in rows}
    assert {"finger.l1", "contact.e", "drop.height", "finger.effective_mass"} <= keys
    assert all(row["window_deg"] > 0 for row in rows)


@pytest.mark.parametrize("args,fragment", [
    (["table", "--D", "4", "--sensitivity", "--delta", "0"], "--delta=0 is out of range"),
    (["table", "--target", "cylinder", "--sensitivity"], "--sensitivity is for --target ball"),
])
def test_sensitivity_bad_input(runner, args, fragment):
    assert_bad_input(run(runner, *args), fragment)


def test_plot_sensitivity(runner, tmp_path):
    out = tmp_path / "s.png"
    r = run(runner, "plot", "sensitivity", "--D", "4,6", "-o", str(out))
    assert r.exit_code == 0, r.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # seconds a D with a numerically solved model: off a terminal, one line at the end
    assert [ln for ln in r.stderr.splitlines() if "D solved" in ln] == [
        next(ln for ln in r.stderr.splitlines() if ln.startswith("catchplan: 2 D solved in"))]


def _cyl_records(path, strikes=True):
    import json

    recs = []
    for th, w, dt in ((20.0, 14.0, 0.0), (40.0, 19.0, 0.5), (50.0, -9.0, 40.0)):
        recs.append({"theta_deg": th, "caught": True, "strike_dt_ms": dt if strikes else None,
                     "omega_meas_rad_s": w if strikes else None,
                     "omega_at_contact_rad_s": ({"coulomb": w + 1, "paper": w - 1}
                                                if strikes else {})})
    path.write_text(json.dumps({"records": recs}))
    return path


def test_plot_omega_sim_draws_records(runner, tmp_path):
    out = tmp_path / "w.png"
    r = run(runner, "plot", "omega-sim", str(_cyl_records(tmp_path / "c.json")), "-o", str(out))
    assert r.exit_code == 0, r.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_omega_sim_without_strikes_is_bad_input(runner, tmp_path):
    r = run(runner, "plot", "omega-sim", str(_cyl_records(tmp_path / "c.json", strikes=False)),
            "-o", str(tmp_path / "w.png"))
    assert_bad_input(r, "no trial with a strike")
    (tmp_path / "x.json").write_text('{"cells": []}')
    assert_bad_input(run(runner, "plot", "omega-sim", str(tmp_path / "x.json")), "holds no trial records")


def test_progress_off_a_terminal_is_one_line_at_the_end(tmp_path):
    """Off a terminal (a log, CI) long work says once, at the end, what it did: no
    carriage returns; on a terminal it draws a bar (click's progressbar)."""
    from click.testing import CliRunner

    from catchplan.cli import cli

    r = CliRunner().invoke(cli, ["sweep", "--D", "6", "--trials", "2", "--vision", "ideal",
                                 "--out", str(tmp_path / "s.jsonl")])
    assert r.exit_code == 0, r.output
    assert "\r" not in r.stderr
    assert [ln for ln in r.stderr.splitlines() if "trials in" in ln] == [
        next(ln for ln in r.stderr.splitlines() if ln.startswith("catchplan: 2 trials in"))]


@pytest.mark.parametrize("log,at,measured", [("ball-alpha.jsonl", "contact", "read"),
                                             ("cylinder-plain.jsonl", "contact", "read"),
                                             ("ball-knock.jsonl", "finger", "read"),
                                             ("ball-knock-fine.jsonl", "finger", "knock")])
def test_model_errors_are_each_cells_records_against_every_model(runner, log, at, measured):
    """``sweep --summary --model-errors``: per cell, each model's mean and largest |measured
    - model at the contact| over the trials that measured one, recomputed here from the
    committed log's records (U_alpha in deg, omega in % of the measured); ``--at finger``
    the same at the finger as it was (the tip-state models' ``alpha_at_finger_deg``);
    ``--measured knock`` against the direction right after the knock (``alpha_knock_deg``)."""
    import json
    import math
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "figures" / log
    r = run(runner, "sweep", "--summary", str(path), "--model-errors", "--at", at,
            "--measured", measured, "--format", "json")
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)["model_errors"]
    lines = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
    ball = "ball" in log
    meas, pred = ((f"alpha_{'meas' if measured == 'read' else 'knock'}_deg",
                   f"alpha_at_{at}_deg") if ball
                  else ("omega_meas_rad_s", "omega_at_contact_rad_s"))
    checked = 0
    for row in rows:
        cell = {k: row[k] for k in lines[0]["cell"]}
        recs = [ln["record"] for ln in lines if ln["cell"] == cell
                and ln["record"].get(meas) is not None and ln["record"].get(pred)]
        assert row["measured"] == len(recs)
        for m in (recs[0][pred] if recs else {}):
            errs = [abs(x[meas] - x[pred][m]) * (1 if ball else 100 / abs(x[meas])) for x in recs]
            assert row[f"{m}_mean_abs"] == pytest.approx(sum(errs) / len(errs))
            assert row[f"{m}_max_abs"] == pytest.approx(max(errs))
            assert row[f"{m}_within"] == sum(e <= (1.0 if ball else 10.0) for e in errs)
            checked += 1
    assert checked >= 8 and all(math.isfinite(v) for r_ in rows for k, v in r_.items()
                                if k.endswith("_mean_abs"))
    r = run(runner, "sweep", "--summary", str(path), "--model-errors", "--compare", "alpha_d=0")
    assert r.exit_code == 2 and "exclude each other" in r.stderr


def test_the_clis_model_error_choices_are_the_referees():
    """``--at`` and ``--measured`` offer what :mod:`catchplan.validation.referee` knows."""
    from catchplan.cli import common
    from catchplan.validation import referee

    assert common.AT_CHOICES == referee.AT and common.MEASURED_CHOICES == referee.MEASURED


def _log_before_the_finger(figures, tmp_path):
    """The first lines of a committed ball log as a log written before the finger at the
    knock and the direction right after it were recorded (records grow: docs/design.md)."""
    import json

    out = tmp_path / "old-ball.jsonl"
    lines = (figures / "ball-alpha.jsonl").read_text().splitlines()[:5]
    with out.open("w") as f:
        for ln in lines:
            d = json.loads(ln)
            for key in ("finger_at_contact", "alpha_at_finger_deg", "alpha_knock_deg"):
                d["record"].pop(key, None)
            f.write(json.dumps(d) + "\n")
    return out


def _referee_before_the_finger(figures, tmp_path):
    """A committed ball referee document as one written before the finger at the knock was
    recorded."""
    import json

    doc = json.loads((figures / "referee-ball-mu0.json").read_text())
    for rec in doc["records"]:
        for key in ("finger_at_contact", "alpha_at_finger_deg", "error_finger"):
            rec.pop(key, None)
    out = tmp_path / "old-referee.json"
    out.write_text(json.dumps(doc))
    return out


def test_the_finger_as_it_was_is_refused_where_no_record_has_it(runner, tmp_path):
    """``--at finger`` on a log written before the finger was recorded, on the cylinder
    (it has no tip-state prediction) and without ``--model-errors``: one line, exit 2."""
    from pathlib import Path

    figures = Path(__file__).resolve().parents[2] / "figures"
    old = _log_before_the_finger(figures, tmp_path)
    assert run(runner, "sweep", "--summary", str(figures / "ball-alpha.jsonl"), "--model-errors",
               "--at", "finger").exit_code == 0  # the control: today's records have it
    assert_bad_input(run(runner, "sweep", "--summary", str(old),
                         "--model-errors", "--at", "finger"), "written before it was recorded")
    assert_bad_input(run(runner, "sweep", "--summary", str(figures / "cylinder-plain.jsonl"),
                         "--model-errors", "--at", "finger"), "no predictions there")
    assert_bad_input(run(runner, "sweep", "--summary", str(figures / "ball-knock.jsonl"),
                         "--at", "finger"), "--at is for --model-errors")
    assert run(runner, "referee", "--summary", str(figures / "referee-ball-mu0.json"),
               "--at", "finger").exit_code == 0  # the control: today's documents have it
    assert_bad_input(run(runner, "referee", "--summary",
                         str(_referee_before_the_finger(figures, tmp_path)),
                         "--at", "finger"), "written before they were recorded")
    assert_bad_input(run(runner, "sweep", "--summary", str(old),
                         "--model-errors", "--measured", "knock"), "written before it was recorded")
    assert_bad_input(run(runner, "sweep", "--summary", str(figures / "cylinder-plain.jsonl"),
                         "--model-errors", "--measured", "knock"), "no such measurement")
    assert_bad_input(run(runner, "sweep", "--summary", str(figures / "ball-knock.jsonl"),
                         "--measured", "knock"), "--measured is for --model-errors")


def test_plot_tip_state_draws_the_committed_knocks(runner, tmp_path):
    from pathlib import Path

    log = Path(__file__).resolve().parents[2] / "figures" / "ball-knock.jsonl"
    out = tmp_path / "t.png"
    r = run(runner, "plot", "tip-state", str(log), "-o", str(out))
    assert r.exit_code == 0, r.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert_bad_input(run(runner, "plot", "tip-state", str(log), "--model", "coulomb", "-o",
                         str(tmp_path / "c.png")), "no knock in the records")
    assert not (tmp_path / "c.png").exists()
