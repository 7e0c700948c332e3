"""Strategy files and ``catchplan design``: the file round-trips, a design screens on one set
of seeds and confirms on another, and validate and sweep apply what it chose."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from catchplan.params import load
from catchplan.validation import strategy as st
from catchplan.validation import sweep

EXE = Path(sys.executable).with_name("catchplan")


def test_a_strategy_file_reads_back_what_was_written(tmp_path):
    s = st.Strategy("ball", "namiki2004", "coulomb", "render", 5, 3, 10, "catchplan design",
                    load().as_dict(), {"catchplan": "0.1.0"},
                    (st.Choice(2.0, {"alpha_d_deg": -20.0}, caught=9, trials=10, rate=0.9,
                               wilson95_low=0.6, wilson95_high=0.98,
                               screened={"-20": "3/3", "2.5": "0/3"}, seeds=(4, 8)),
                     st.Choice(6.0, {"alpha_d_deg": 0.0}, caught=10, trials=10, rate=1.0,
                               wilson95_low=0.72, wilson95_high=1.0, seeds=(1,))))
    path = tmp_path / "s.toml"
    st.write(path, s)
    back = st.read(path)
    assert back == st.Strategy(**{**s.__dict__, "source": repr(str(path))})
    assert back.controls(back.require(2.0)) == {"alpha": -20.0}
    assert back.cell(back.require(6.0)) == {"alpha_d": 0.0}
    with pytest.raises(st.StrategyError, match="no choice at D=4 cm; it has 2, 6"):
        back.require(4.0)
    back.check_setup("ball", load())
    with pytest.raises(st.StrategyError, match="designed for other parameters"):
        back.check_setup("ball", load().replace({"contact.mu": 0.3}))


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("design")
    out = folder / "ball.toml"
    r = subprocess.run([str(EXE), "design", "--D", "6", "--alphas", "-20,0", "--screen-trials",
                        "1", "--trials", "2", "--seed", "3", "--vision", "ideal", "--out",
                        str(out), "--format", "json"], capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stderr
    return out, json.loads(r.stdout)


def test_design_confirms_on_seeds_the_screening_did_not_use(designed):
    out, doc = designed
    s = st.read(out)
    screen, confirm = (sweep.read_log(p)[0] for p in
                       (out.with_name("ball.screen.jsonl"), out.with_name("ball.confirm.jsonl")))
    assert len(screen) == 2 and len(confirm) == 2  # 2 candidates x 1; the choice x 2
    assert not {ln["seed"] for ln in screen} & {ln["seed"] for ln in confirm}
    (c,) = s.choices
    assert c.value == 6.0 and c.fields["alpha_d_deg"] in (-20.0, 0.0)
    assert list(c.seeds) == [ln["seed"] for ln in sorted(confirm, key=lambda ln: ln["trial"])]
    assert c.caught == sum(ln["record"]["caught"] for ln in confirm)
    assert set(c.screened) == {"-20", "0"}
    assert doc["choices"][0]["alpha_d_deg"] == c.fields["alpha_d_deg"]
    assert tomllib.loads(out.read_text())["command"].startswith("catchplan design --target ball")


def test_validate_and_sweep_apply_the_strategy(designed, tmp_path):
    out, _ = designed
    alpha = st.read(out).require(6.0).fields["alpha_d_deg"]
    r = subprocess.run([str(EXE), "validate", "--D", "6", "--strategy", str(out), "--vision",
                        "ideal", "--format", "json"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["records"][0]["alpha_d_deg"] == alpha
    assert doc["strategy"]["source"] == repr(str(out))
    log = tmp_path / "s.jsonl"
    r = subprocess.run([str(EXE), "sweep", "--D", "6", "--strategy", str(out), "--trials", "1",
                        "--vision", "ideal", "--out", str(log)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    (ln,) = sweep.read_log(log)[0]
    assert ln["cell"] == {"D_cm": 6.0, "alpha_d": alpha}


def _validate(*args):
    r = subprocess.run([str(EXE), "validate", *args, "--format", "json"], capture_output=True,
                       text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_validate_uses_the_presets_strategy_and_the_papers_alpha_is_a_control_that_loses():
    """`catchplan validate --D 3` knocks toward the alpha_d the preset's design chose for
    3 cm and catches; the paper's alpha_d = 0 (`--alpha 0`) on the same seeds does not."""
    shipped = st.preset_strategy("namiki2004", "ball")
    assert shipped is not None and shipped.choice_at(3.0) is not None
    alpha = shipped.require(3.0).fields["alpha_d_deg"]
    designed = _validate("--D", "3", "--trials", "3")
    assert "namiki2004" in designed["strategy"]["source"]
    assert all(r["alpha_d_deg"] == alpha for r in designed["records"])
    paper = _validate("--D", "3", "--trials", "3", "--alpha", "0")
    assert paper["strategy"] is None
    caught = [sum(r["caught"] for r in d["records"]) for d in (designed, paper)]
    assert caught[0] >= 2 and caught[1] <= 1, caught


def test_the_presets_cylinder_strategy_says_how_it_strikes():
    """Each strike choice carries its planned root speed (within the finger's) and F2's
    delay, and becomes validate's controls; a plain close has no speed."""
    s = st.preset_strategy("namiki2004", "cylinder")
    assert s is not None
    top = load().finger.speed
    for c in s.choices:
        if c.fields["action"] == "strike":
            assert 0 < c.fields["root_speed_rad_s"] <= top
            assert s.controls(c) == {"plain": False,
                                     "strike_offset_ms": c.fields["strike_offset_ms"]}
        else:
            assert s.controls(c) == {"plain": True}


def test_a_strategy_runs_under_other_conditions_but_not_another_set_up():
    """The drop and the vision are the conditions a strategy is tested under; the hand, the
    target and the contact are the set-up it was designed for."""
    from catchplan import params

    s = st.preset_strategy("namiki2004", "ball")
    realistic = params.load(conditions="realistic")
    assert (realistic.drop.scatter, realistic.drop.lateral) == (0.005, 0.005)
    assert realistic.sources["drop.lateral"].kind == "assumed"
    s.check_setup("ball", realistic)  # conditions: applied, and said
    assert st.conditions_note(s, realistic.as_dict()) == (
        "designed under drop.lateral = 0, drop.scatter = 0; run under drop.lateral = 0.005, "
        "drop.scatter = 0.005")
    assert st.conditions_note(s, load().as_dict()) == ""
    for setup in ({"contact.e": 0.5}, {"hand.torque_limit": 2.0}, {"ball.mass": 0.05}):
        with pytest.raises(st.StrategyError, match="designed for other parameters"):
            s.check_setup("ball", load().replace(setup))
    # a config's or --set's value wins over the named conditions
    assert params.load(conditions="realistic",
                       overrides={"drop.lateral": 0.001}).drop.lateral == 0.001


def test_validate_applies_the_presets_strategy_under_other_conditions_and_says_so():
    got = _validate("--D", "4", "--trials", "1", "--vision", "ideal", "--set",
                    "drop.scatter=0.003")
    assert "namiki2004" in got["strategy"]["source"]
    assert got["strategy"]["conditions"] == ("designed under drop.scatter = 0; run under "
                                             "drop.scatter = 0.003")
    assert got["records"][0]["alpha_d_deg"] == st.preset_strategy("namiki2004", "ball") \
        .choice_at(4.0).fields["alpha_d_deg"]
    r = subprocess.run([str(EXE), "validate", "--D", "4", "--conditions", "nosuch"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "realistic" in r.stderr


@pytest.mark.parametrize("path", sorted([*st.preset_strategy_path("namiki2004", "ball").parent
                                         .glob("*.toml"),
                                         *(Path(__file__).resolve().parents[2] / "figures")
                                         .glob("*.toml")]), ids=lambda p: p.name)
def test_a_shipped_strategys_command_makes_its_set_up_and_conditions(path):
    """The first line's command, as it stands, asks for every parameter the file records:
    the preset, its --config, its --conditions and its --set."""
    import shlex

    from catchplan.cli.common import simulation_params

    data = tomllib.loads(path.read_text())
    args = shlex.split(data["command"])
    opts: dict[str, list[str]] = {}
    for flag, value in zip(args, args[1:]):
        if flag in ("--preset", "--config", "--conditions", "--set"):
            opts.setdefault(flag, []).append(value)
    p = simulation_params(opts.get("--preset", ["namiki2004"])[0],
                          (opts.get("--config") or [None])[0], opts.get("--set", []),
                          conditions=(opts.get("--conditions") or [None])[0])
    flat, preset = p.as_dict(), data["preset"]
    assert st.differing_params(data["params"], flat, preset) == ""
    assert st.condition_changes(data["params"], flat, preset) == {}


def test_the_preset_ships_a_strategy_per_set_up_and_validate_finds_the_one_that_fits(p):
    """The padded hand has its own strategy (`-pad`), the preset's hand its own; a set-up
    neither was designed for gets none."""
    own = st.preset_strategy_for("namiki2004", "ball", p.as_dict())
    padded = st.preset_strategy_for("namiki2004", "ball",
                                    p.replace({"hand.pad_width": 0.02}).as_dict())
    assert own is not None and own[0] == "namiki2004-ball.toml"
    assert own[1] == st.preset_strategy("namiki2004", "ball")
    assert own[1].source == "preset namiki2004's ball strategy"  # a header names it as before
    assert padded is not None and padded[0] == "namiki2004-ball-pad.toml"
    # the conditions are not the set-up: the padded strategy under an exact drop is still it
    assert padded[1].params["drop.lateral"] == 0.005
    assert st.preset_strategy_for("namiki2004", "ball",
                                  p.replace({"contact.mu": 0.3}).as_dict()) is None
    assert [n for n, _ in st.preset_strategies("namiki2004", "cylinder")] == [
        "namiki2004-cylinder.toml"]


WIDE = Path(__file__).resolve().parents[2] / "figures" / "cylinder-wide.toml"


@pytest.mark.parametrize("args,fragment", [
    (["--D", "4", "--alpha", "-10"], "--strategy chooses alpha_d at each D; do not give --alpha"),
    (["--target", "cylinder", "--theta", "30", "--plain"],
     "--strategy chooses plain at each theta; do not give --plain"),
    (["--target", "cylinder", "--theta", "30", "--strike-offset-ms", "1"],
     "do not give --strike-offset-ms"),
    (["--target", "cylinder", "--theta", "60", "--carry"],
     "the strategy chooses plain close at 60 deg: --plain/--open-hand and --carry exclude"),
    (["--target", "cylinder", "--theta", "30,60", "--open-hand"],
     "the strategy chooses plain close at 60 deg: --plain and --open-hand exclude"),
])
def test_validate_refuses_an_option_the_strategy_overrides_or_contradicts(args, fragment):
    """A strategy file's choice would silently win over an option that says otherwise
    (the plain close that struck): such an option is refused in one line, as `sweep
    --strategy` refuses a --vary of what the strategy chooses."""
    from click.testing import CliRunner

    from catchplan.cli import cli

    path = WIDE if "cylinder" in args else st.preset_strategy_path("namiki2004", "ball")
    r = CliRunner().invoke(cli, ["validate", *args, "--strategy", str(path), "--trials", "1",
                            "--vision", "ideal"], catch_exceptions=False)
    assert r.exit_code == 2 and r.stdout == "", r.output
    assert r.stderr.strip().count("\n") == 0 and fragment in r.stderr, r.stderr


def test_a_control_on_top_of_a_strategy_still_applies():
    """--q1d-offset is a control the strategy does not choose: it knocks at the strategy's
    q1d plus the offset (the strategy's alpha_d kept), where without it at q1d."""
    path = str(st.preset_strategy_path("namiki2004", "ball"))
    base = _validate("--D", "4", "--trials", "1", "--vision", "ideal", "--strategy", path)
    off = _validate("--D", "4", "--trials", "1", "--vision", "ideal", "--strategy", path,
                    "--q1d-offset", "20")
    b, o = base["records"][0], off["records"][0]
    assert o["alpha_d_deg"] == b["alpha_d_deg"] == st.preset_strategy(
        "namiki2004", "ball").require(4.0).fields["alpha_d_deg"]
    # the knock's q1d is looked up at the D vision measures as the run-up goes: within a
    # degree of the strategy's plus the offset, and the ball leaves far from alpha_d
    assert o["q1d_deg"] == pytest.approx(b["q1d_deg"] + 20.0, abs=1.5)
    assert abs(o["alpha_meas_deg"] - b["alpha_meas_deg"]) > 10.0


def test_a_choice_that_sets_the_open_lean_round_trips_and_becomes_its_controls(tmp_path):
    """A cylinder choice may set the schema's extra ``open_lean_deg``: the file writes it
    only where set, reads it back, and validate's controls and sweep's cell carry it; a
    lean out of its range, or not a number, is refused in one line."""
    plain = {"action": "plain", "root_speed_rad_s": float("nan"), "strike_offset_ms": 0.0}
    s = st.Strategy("cylinder", "namiki2004", "cascade", "render", 1, 2, 2, "catchplan design",
                    load().as_dict(), {"catchplan": "0.1.0"},
                    (st.Choice(50.0, plain, caught=2, trials=2, rate=1.0, wilson95_low=0.34,
                               wilson95_high=1.0, seeds=(1, 2)),
                     st.Choice(60.0, {**plain, "open_lean_deg": 75.0}, caught=2, trials=2,
                               rate=1.0, wilson95_low=0.34, wilson95_high=1.0, seeds=(3, 4))))
    path = tmp_path / "c.toml"
    st.write(path, s)
    text = path.read_text()
    assert text.count("open_lean_deg") == 1
    back = st.read(path)
    assert back.require(60.0).fields["open_lean_deg"] == 75.0
    assert back.controls(back.require(60.0)) == {"plain": True, "open_lean_deg": 75.0}
    assert back.cell(back.require(60.0)) == {"plain": 1.0, "open_lean_deg": 75.0}
    assert back.controls(back.require(50.0)) == {"plain": True}  # the control: none set
    assert "open-lean 75 deg" in back.describe(back.require(60.0))
    for bad, why in (("95.0", "out of range"), ("true", "not a float")):
        path.write_text(text.replace("open_lean_deg = 75.0", f"open_lean_deg = {bad}"))
        with pytest.raises(st.StrategyError, match=why):
            st.read(path)


def test_a_cylinder_design_screens_plain_closes_from_the_leans_it_is_given(tmp_path):
    """`design --target cylinder --open-leans 75` screens three candidates at a theta (the
    strike, the plain close from 30 deg, the plain close from 75), names each in the file's
    screening counts, and the file's choice runs as chosen in `validate --strategy`."""
    out = tmp_path / "wide.toml"
    r = subprocess.run([str(EXE), "design", "--target", "cylinder", "--theta", "60",
                        "--open-leans", "75", "--screen-trials", "2", "--round-trials", "1",
                        "--trials", "2", "--seed", "3", "--vision", "ideal", "--out", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    screen, _ = sweep.read_log(out.with_name("wide.screen.jsonl"))
    cells = {tuple(sorted(ln["cell"].items())) for ln in screen}
    # two rounds of one trial (after one nothing is beaten beyond chance): the second
    # resumed a log whose cells differ in the extra they set
    assert len(cells) == 3 and len(screen) == 6
    assert {"theta_deg": 60.0, "plain": 1.0, "open_lean_deg": 75.0} in [ln["cell"] for ln in screen]
    s = st.read(out)
    (c,) = s.choices
    assert set(c.screened) == {"strike", "plain", "plain open_lean_deg=75"}
    assert "--open-leans 75" in s.command
    summary = subprocess.run([str(EXE), "sweep", "--summary",
                              str(out.with_name("wide.screen.jsonl"))],
                             capture_output=True, text=True, timeout=300)
    assert summary.returncode == 0 and "open_lean_deg" in summary.stdout, summary.stderr
    doc = _validate("--target", "cylinder", "--theta", "60", "--strategy", str(out), "--vision",
                    "ideal")
    lean = c.fields.get("open_lean_deg")
    # the run says the lean where the choice sets one, and only there
    assert ("open-lean 75 deg" in doc["strategy"]["choices"]) == (lean == 75.0)


def test_validate_uses_the_presets_cylinder_strategy_unless_a_control_is_given():
    """The lean's option is unset unless given, so it does not count as asking for
    something else: the preset's strategy plans the strike; --open-lean given, it does not."""
    assert _validate("--target", "cylinder", "--theta", "50", "--vision", "ideal")["strategy"]
    asked = _validate("--target", "cylinder", "--theta", "50", "--vision", "ideal", "--plain",
                      "--open-lean", "45")
    assert asked["strategy"] is None and asked["open_lean_deg"] == 45.0
