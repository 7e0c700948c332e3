"""The command line through click's CliRunner: output formats and bad input."""

import csv
import io
import json
import math

import pytest
from click.testing import CliRunner

from ._helpers import assert_bad_input, run


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


def test_version_and_help(runner):
    r = run(runner, "--version")
    assert r.exit_code == 0 and "catchplan" in r.output
    r = run(runner, "--help")
    assert r.exit_code == 0
    for cmd in ("table", "plot", "derive", "params", "fit"):
        assert cmd in r.output


def test_table_text_has_the_requested_rows(runner):
    """The README's command for the paper's two values: its model and its point finger."""
    r = run(runner, "table", "--D", "4,6", "--alpha", "0", "--model", "paper", "--set",
            "finger.tip_radius=0")
    assert r.exit_code == 0, r.output
    lines = [ln for ln in r.stdout.splitlines() if not ln.startswith("#")]
    assert lines[0].split()[:3] == ["D_cm", "alpha_d_deg", "q1d_deg"]
    q = [float(ln.split()[2]) for ln in lines[1:]]
    assert q == pytest.approx([-37.4, -54.7], abs=0.3)


def test_table_json_document(runner):
    r = run(runner, "table", "--D", "2:8:2", "--alpha", "0", "--format", "json")
    assert r.exit_code == 0
    doc = json.loads(r.stdout)
    assert doc["model"] == "routh" and doc["params"]["ball.radius"] == 0.035
    assert doc["params"]["finger.effective_mass"] == "inf"
    assert [row["D_cm"] for row in doc["rows"]] == [2, 4, 6, 8]
    for row in doc["rows"]:
        assert row["reachable"] is True
        assert {"alpha_d_deg", "q1d_deg", "contact_angle_deg", "stick"} <= set(row)


def test_table_csv(runner):
    r = run(runner, "table", "--D", "4", "--alpha", "-5:5:5", "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert [float(x["alpha_d_deg"]) for x in rows] == [-5, 0, 5]


def test_table_default_alpha_range_is_clipped_silently(runner, p):
    from catchplan import ball

    lo = math.degrees(ball.alpha_ranges(0.085, p, ball.DEFAULT_BALL_MODEL)[0][0])
    assert -30 < lo < 30  # part of the default -30:30:5 is out of reach at D = 8.5 cm
    r = run(runner, "table", "--D", "8.5")
    assert r.exit_code == 0 and r.stderr == ""
    alphas = [float(ln.split()[1]) for ln in r.stdout.splitlines()[2:]]
    assert alphas == [a for a in range(-30, 31, 5) if a >= lo]


def test_partly_unreachable_list_notes_and_marks(runner):
    r = run(runner, "table", "--D", "4,40", "--alpha", "0", "--format", "json")
    assert r.exit_code == 0
    doc = json.loads(r.stdout)
    assert [row["reachable"] for row in doc["rows"]] == [True, False]
    assert "D=40 cm" in r.stderr and "reachable D" in r.stderr


def test_set_and_model_change_the_answer(runner):
    a = json.loads(run(runner, "table", "--D", "4", "--alpha", "0", "--format", "json").stdout)
    b = json.loads(run(runner, "table", "--D", "4", "--alpha", "0", "--format", "json",
                       "--set", "contact.e=0.8").stdout)
    c = json.loads(run(runner, "table", "--D", "4", "--alpha", "0", "--format", "json",
                       "--model", "paper").stdout)
    assert b["params"]["contact.e"] == 0.8
    assert abs(a["rows"][0]["q1d_deg"] - b["rows"][0]["q1d_deg"]) > 0.1
    assert abs(a["rows"][0]["q1d_deg"] - c["rows"][0]["q1d_deg"]) > 1.0 and c["model"] == "paper"


def test_mu_does_not_matter_where_the_knock_sticks(runner):
    """At alpha_d = 0, D = 4 cm the coulomb contact sticks: the answer is free of mu."""
    a = json.loads(run(runner, "table", "--D", "4", "--alpha", "0", "--format", "json").stdout)
    b = json.loads(run(runner, "table", "--D", "4", "--alpha", "0", "--format", "json",
                       "--set", "contact.mu=0.6").stdout)
    assert a["rows"][0]["stick"] is True
    assert a["rows"][0]["q1d_deg"] == pytest.approx(b["rows"][0]["q1d_deg"], abs=1e-9)


@pytest.mark.parametrize("args,fragment", [
    (["table", "--D", "abc"], "--D 'abc' is not a number"),
    (["table", "--D", "nan"], "not finite"),
    (["table", "--D", "-2"], "--D=-2 is out of range"),
    (["table", "--D", "40"], "reachable D"),
    (["table", "--D", "4", "--alpha", "-80"], "unreachable at D=4 cm (reachable: ["),
    (["table", "--D", "4", "--alpha", "200"], "--alpha=200 is out of range"),
    (["table", "--D", "4", "--set", "contact.e=1.5"], "contact.e=1.5 is out of range; valid range [0, 1]"),
    (["table", "--D", "4", "--set", "ball.radius=-1"], "ball.radius=-1 is out of range"),
    (["table", "--D", "4", "--set", "ball.mass=0"], "ball.mass=0 is out of range"),
    (["table", "--D", "4", "--set", "nosuch.key=1"], "unknown parameter key 'nosuch.key'"),
    (["table", "--D", "4", "--set", "finger.l1"], "not KEY=VALUE"),
    (["table", "--D", "4", "--model", "magic"], "'magic' is not a ball model"),
    (["table", "--D", "4", "--preset", "nosuch"], "unknown preset 'nosuch'"),
    (["table", "--D", "4", "--config", "/nonexistent.toml"], "does not exist"),
    (["table", "--D", "2:8:-2"], "step -2 does not lead"),
    (["plot", "alpha-q1", "-o", "fig.bmp"], "unknown format 'bmp'"),
    (["plot", "geometry", "--D", "6", "--q1", "40"], "gives no valid knock"),
    (["fit", "--free", "finger.nosuch"], "unknown parameter key"),
    (["fit", "--free", "finger.base,contact.e,contact.mu"], "cannot be fitted to 2 reference"),
    (["nosuchcommand"], "No such command"),
])
def test_bad_input_is_one_line_and_status_2(runner, args, fragment):
    assert_bad_input(run(runner, *args), fragment)


def test_failed_plot_keeps_an_existing_file(runner, tmp_path):
    path = tmp_path / "fig.png"
    path.write_bytes(b"old")
    r = run(runner, "plot", "geometry", "--D", "6", "--q1", "40", "-o", str(path))
    assert r.exit_code == 2
    assert path.read_bytes() == b"old"
    assert list(tmp_path.iterdir()) == [path]


def test_params_lists_every_key_with_source(runner):
    from catchplan.params import SPECS

    r = run(runner, "params", "--format", "json")
    rows = json.loads(r.stdout)["params"]
    assert [x["key"] for x in rows] == list(SPECS)
    assert all(x["source"] in ("paper", "assumed", "fitted", "derived") for x in rows)


def test_params_toml_round_trips_through_config(runner, tmp_path):
    r = run(runner, "params", "--format", "toml", "--set", "contact.mu=0.45")
    cfg = tmp_path / "my.toml"
    cfg.write_text(r.stdout)
    doc = json.loads(run(runner, "table", "--D", "4", "--alpha", "0", "--format", "json",
                         "--config", str(cfg)).stdout)
    assert doc["params"]["contact.mu"] == 0.45


def test_derive_json_is_keyed_by_equation_and_parsable(runner):
    import sympy as sp

    r = run(runner, "derive", "--format", "json")
    whole = json.loads(r.stdout)
    assert whole["model"] == "all" and "sympy" in whole["versions"]
    doc = whole["equations"]
    for key in ("6", "7", "8", "9", "10", "11", "12", "coulomb"):
        assert key in doc
    assert doc["7"]["matches_printed"] is True
    ux = sp.parse_expr(doc["7"]["expressions"]["u_xp"])
    printed = sp.parse_expr("u_x + mu*(1 + e)*(v_y - u_y)")
    assert sp.simplify(ux - printed) == 0
    for entry in doc.values():
        for text in entry["expressions"].values():
            sp.parse_expr(text)


def test_derive_text_and_latex(runner):
    r = run(runner, "derive")
    assert "eq 7:" in r.stdout and "equals the paper's printed form" in r.stdout
    r = run(runner, "derive", "--latex")
    assert ("theta = \\operatorname{atan}_{2}{\\left(r_{oX} - r_{pX},r_{oY} - r_{pY} \\right)}"
            in r.stdout)
    assert "\\mu" in r.stdout


def test_fit_reproduces_the_preset_and_writes_a_config(runner, tmp_path):
    out = tmp_path / "fitted.toml"
    r = run(runner, "fit", "--format", "json", "--write", str(out))
    doc = json.loads(r.stdout)
    assert doc["rms_residual_deg"] < 0.01
    assert 0.5 <= doc["values"]["contact.e"] <= 0.9
    assert out.exists()
    # the preset's base and e are this fit's (to the digits the preset states)
    assert doc["values"]["finger.base"] == pytest.approx(0.049057, abs=5e-7)
    assert doc["values"]["contact.e"] == pytest.approx(0.6925, abs=5e-5)
    assert doc["fitted_under"] == {"finger.tip_radius": 0.0}
    t = json.loads(run(runner, "table", "--D", "4,6", "--alpha", "0", "--model", "paper",
                       "--config", str(out), "--format", "json").stdout)
    # the written set keeps the simulated hand's 5 mm tip: the paper's values are its
    # point finger's, one --set away
    assert t["params"]["finger.tip_radius"] == 0.005
    assert [row["q1d_deg"] for row in t["rows"]] != pytest.approx([-37.4, -54.7], abs=0.3)
    t = json.loads(run(runner, "table", "--D", "4,6", "--alpha", "0", "--model", "paper",
                       "--config", str(out), "--set", "finger.tip_radius=0",
                       "--format", "json").stdout)
    assert [row["q1d_deg"] for row in t["rows"]] == pytest.approx([-37.4, -54.7], abs=0.01)


def test_fit_grid_reports_the_default_models_spread(runner):
    r = run(runner, "fit", "--grid", "contact.mu=0.1:0.5:0.2", "--format", "json")
    doc = json.loads(r.stdout)
    assert len(doc["rows"]) == 3
    assert all(row["rms_residual_deg"] < 0.05 for row in doc["rows"])
    assert doc["routh_spread_deg"]["routh_q1d_D4_deg"] > 0.5
    # a grid takes seconds: off a terminal, its progress is one line at the end
    assert [ln for ln in r.stderr.splitlines() if "refitted" in ln] == [
        next(ln for ln in r.stderr.splitlines() if ln.startswith("catchplan: 3 grid points "
                                                                 "refitted in"))]
    assert "\r" not in r.stderr


def test_fit_grid_reports_the_compared_models_q1d(runner):
    """--compare routh: each row's q1d is routh's eq 13 at that row's refitted parameters."""
    import math

    from catchplan import ball, params

    r = run(runner, "fit", "--grid", "contact.mu=0.1:0.5:0.4", "--compare", "routh",
            "--format", "json")
    doc = json.loads(r.stdout)
    assert doc["compare"] == "routh" and doc["routh_spread_deg"]["routh_q1d_D4_deg"] > 0.5
    for row in doc["rows"]:
        p = params.load().replace({"contact.mu": row["contact.mu"],  # the preset's 5 mm tip
                                   "finger.base": row["finger.base"], "contact.e": row["contact.e"]})
        want = math.degrees(ball.q1d(0.0, 0.06, p, "routh").q1d)
        assert row["routh_q1d_D6_deg"] == pytest.approx(want, abs=1e-4)


def test_fit_reference_csv(runner, tmp_path):
    ref = tmp_path / "ref.csv"
    ref.write_text("D_cm,alpha_d_deg,q1d_deg\n4,0,-37.4\n6,0,-54.7\n")
    r = run(runner, "fit", "--reference", str(ref), "--format", "json")
    assert json.loads(r.stdout)["rms_residual_deg"] < 0.01
    bad = tmp_path / "bad.csv"
    bad.write_text("D,q\n1,2\n")
    r = run(runner, "fit", "--reference", str(bad))
    assert r.exit_code == 2 and "needs columns" in r.stderr


@pytest.mark.parametrize("args,name", [
    (["plot", "alpha-q1", "--D", "2,4,6,8"], "a.png"),
    (["plot", "q1d-D", "--D", "1:9:1"], "b.svg"),
    (["plot", "geometry", "--D", "6", "--q1", "-55"], "c.pdf"),
    (["plot", "geometry", "--D", "4"], "d.png"),
])
def test_plots_write_valid_images(runner, tmp_path, args, name):
    path = tmp_path / name
    r = run(runner, *args, "-o", str(path))
    assert r.exit_code == 0, r.output
    data = path.read_bytes()
    magic = {".png": b"\x89PNG\r\n\x1a\n", ".svg": b"<?xml", ".pdf": b"%PDF"}[path.suffix]
    assert data.startswith(magic) and len(data) > 5000
    if path.suffix == ".png":
        import matplotlib.image as mpimg

        img = mpimg.imread(path)
        assert img.shape[0] > 300 and img.shape[1] > 300
        assert img[..., :3].std() > 0.05  # not a blank canvas
    assert list(tmp_path.iterdir()) == [path]  # no temp file left behind


def test_json_on_stdout_parses_from_the_console_script(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    exe = Path(sys.executable).with_name("catchplan")
    r = subprocess.run([str(exe), "table", "--D", "6", "--alpha", "0", "--format", "json"],
                       capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert math.isfinite(doc["rows"][0]["q1d_deg"])


def test_cylinder_table_json_has_one_field_per_model(runner):
    r = run(runner, "table", "--target", "cylinder", "--theta", "50", "--format", "json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["model"] == "cascade" and doc["target"] == "cylinder"
    (row,) = doc["rows"]
    assert row["theta_deg"] == 50
    for m in ("paper", "normal", "push", "coulomb", "staggered", "cascade"):
        assert math.isfinite(row[f"omega_{m}_rad_s"])
        assert row[f"arm_{m}_mm"] > 0
    # a planned strike is simultaneous: the default's table is coulomb's
    assert row["omega_staggered_rad_s"] == row["omega_coulomb_rad_s"]
    assert row["omega_cascade_rad_s"] == row["omega_coulomb_rad_s"]
    assert row["a_mm"] + row["b_mm"] == pytest.approx(
        (50 / math.cos(math.radians(50)) + 2 * (25 + 5) * math.tan(math.radians(50))), rel=1e-9)


def test_cylinder_table_gives_the_strike_a_microsecond_apart(runner):
    """``omega_apart_rad_s``: the model's omega with the strikes 1 us apart, which is not
    the simultaneous strike's (13 % below at 20 deg, 3 % above at 50 deg for cascade) and
    is the same strike for a model whose contacts start together (coulomb)."""
    rows = {}
    for model in ("cascade", "coulomb"):
        r = run(runner, "table", "--target", "cylinder", "--theta", "0,20,50", "--model", model,
                "--format", "json")
        assert r.exit_code == 0, r.output
        rows[model] = json.loads(r.stdout)["rows"]
    at0, at20, at50 = rows["cascade"]
    assert at0["omega_apart_rad_s"] == 0.0
    assert at20["omega_apart_rad_s"] < 0.9 * at20["omega_cascade_rad_s"]
    assert at50["omega_apart_rad_s"] > at50["omega_cascade_rad_s"]
    assert all(x["omega_apart_rad_s"] == x["omega_coulomb_rad_s"] for x in rows["coulomb"])


def test_cylinder_table_default_is_the_papers_range(runner):
    r = run(runner, "table", "--target", "cylinder", "--model", "normal", "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    assert [float(x["theta_deg"]) for x in rows] == [0, 10, 20, 30, 40, 50]


def test_cylinder_table_marks_contacts_off_the_cylinder(runner):
    r = run(runner, "table", "--target", "cylinder", "--theta", "30,70", "--model", "paper",
            "--format", "json")
    assert r.exit_code == 0
    doc = json.loads(r.stdout)
    assert [x["reachable"] for x in doc["rows"]] == [True, False]
    assert "miss the cylinder" in r.stderr


@pytest.mark.parametrize("args,fragment", [
    (["table", "--target", "cylinder", "--theta", "90"], "--theta=90 is out of range; valid range (-90, 90)"),
    (["table", "--target", "cylinder", "--theta", "x"], "is not a number"),
    (["table", "--target", "cylinder", "--D", "4"], "--D is for --target ball"),
    (["table", "--theta", "30"], "--theta is for --target cylinder"),
    (["table", "--target", "cylinder", "--model", "magic"], "not a cylinder model"),
    (["table", "--model", "normal"], "not a ball model"),
    (["table", "--target", "cylinder", "--set", "cylinder.radius=0"], "cylinder.radius=0 is out of range"),
])
def test_cylinder_bad_input(runner, args, fragment):
    r = run(runner, *args)
    assert r.exit_code == 2, r.output
    err = r.stderr.strip()
    assert "\n" not in err and fragment in err, err


def test_omega_theta_plot(runner, tmp_path):
    path = tmp_path / "w.png"
    r = run(runner, "plot", "omega-theta", "--theta", "0:60:20", "--mu", "0.5", "-o", str(path))
    assert r.exit_code == 0, r.output
    assert path.read_bytes().startswith(b"\x89PNG")


def test_derive_shows_virtual_contact_and_cylinder(runner):
    doc = json.loads(run(runner, "derive", "--format", "json").stdout)["equations"]
    for key in ("1", "2", "4", "5", "14", "15", "15-normal"):
        assert key in doc
    assert doc["15"]["matches_printed"] is True
    assert doc["14g"]["matches_printed"] is True


def test_the_first_command_plans_the_finger_validate_knocks_with(runner):
    """`table --D 4 --alpha -10` prints the q1d the simulated hand is sent to (ideal vision:
    the plan from the true D), names the finger it is for, and `export`'s header says the
    same finger."""
    r = run(runner, "table", "--D", "4", "--alpha", "-10")
    assert r.exit_code == 0, r.output
    assert "finger: 5 mm tip, the hand's chain mobility" in r.stdout.splitlines()[0]
    q_table = float(r.stdout.splitlines()[2].split()[2])
    v = run(runner, "validate", "--D", "4", "--alpha", "-10", "--vision", "ideal", "--trials",
            "1", "--format", "json")
    assert v.exit_code == 0, v.output
    (rec,) = json.loads(v.stdout)["records"]
    assert rec["q1d_deg"] == pytest.approx(q_table, abs=0.1)
    # the paper's point finger, one --set away, plans elsewhere and says so
    r0 = run(runner, "table", "--D", "4", "--alpha", "-10", "--set", "finger.tip_radius=0")
    assert "point tip" in r0.stdout.splitlines()[0] and "not the simulated hand's" in r0.stdout
    assert abs(float(r0.stdout.splitlines()[2].split()[2]) - q_table) > 2.0
    h = run(runner, "export", "--lang", "c")
    assert "Impact model: routh" in h.stdout and "finger: 5 mm tip" in h.stdout
