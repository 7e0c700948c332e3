"""A hostile-input corpus: every invocation here gets one line on stderr and exit status 2
(no traceback, nothing on stdout, no numpy warning), and leaves the files it names as
they were. Each case is a defect class found by trying the tool as a hostile user would."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from ._helpers import assert_bad_input, run

EXE = Path(sys.executable).with_name("catchplan")
FIGURES = Path(__file__).resolve().parents[2] / "figures"


@pytest.fixture
def runner(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return CliRunner()


@pytest.fixture
def files(tmp_path):
    (tmp_path / "notes.txt").write_text("my notes")
    (tmp_path / "binary.csv").write_bytes(b"\x00\x01\x02\xff" * 64)
    (tmp_path / "negD.csv").write_text("D_cm,alpha_d_deg,q1d_deg\n-4,0,-37.4\n")
    (tmp_path / "true.toml").write_text("[contact]\ne = true\n")
    (tmp_path / "bad_density.toml").write_text('[cylinder]\nmass = {density = "x"}\n')
    (tmp_path / "neg_density.toml").write_text("[ball]\ninertia_ratio = {hollow_shell_density = -1}\n")
    ball, cyl = _strategy_text(), _strategy_text(target="cylinder")
    (tmp_path / "unknown_key.toml").write_text(ball.replace("format = 1", "format = 1\nspeed = 3"))
    (tmp_path / "cyl_strategy.toml").write_text(cyl)
    (tmp_path / "other_setup.toml").write_text(ball.replace('"ball.mass" = 0.035',
                                                            '"ball.mass" = 0.05'))
    (tmp_path / "torn.toml").write_text(ball[:300])
    (tmp_path / "no_choice.toml").write_text(ball.split("[[choice]]")[0])
    (tmp_path / "bad_action.toml").write_text(cyl.replace('"strike"', '"smash"', 1))
    os.mkfifo(tmp_path / "fifo.toml")
    os.mkfifo(tmp_path / "fifo.png")
    os.mkfifo(tmp_path / "fifo.urdf")
    return tmp_path


def _strategy_text(target: str = "ball") -> str:
    """A valid strategy file of the preset's set-up, written by the code (not by hand)."""
    from catchplan.params import load
    from catchplan.validation import strategy as st

    choice = (st.Choice(3.0, {"alpha_d_deg": -20.0}, caught=9, trials=10, rate=0.9,
                        wilson95_low=0.6, wilson95_high=0.98, seeds=tuple(range(10)))
              if target == "ball" else
              st.Choice(50.0, {"action": "strike", "root_speed_rad_s": 25.0,
                               "strike_offset_ms": 0.0}, caught=9, trials=10, rate=0.9,
                        wilson95_low=0.6, wilson95_high=0.98, seeds=tuple(range(10))))
    from catchplan.targets import TARGETS

    s = st.Strategy(target, "namiki2004", TARGETS.get(target).default_model, "render", 1, 3, 10,
                    "catchplan design", load().as_dict(), {"catchplan": "0"}, (choice,))
    return st.to_toml(s)


CASES = [
    # files that are not what they are said to be
    (["sweep", "--D", "6", "--trials", "1", "--out", "notes.txt"], "not a sweep log"),
    (["sweep", "--summary", "notes.txt"], "not a sweep log"),
    (["table", "--D", "4", "--config", "/dev/zero"], "not a regular file"),
    (["table", "--D", "4", "--config", "fifo.toml"], "not a regular file"),
    (["fit", "--reference", "binary.csv"], "not UTF-8"),
    (["fit", "--reference", "negD.csv"], "D_cm must be in (0, 20]"),
    (["table", "--D", "4", "--config", "true.toml"], "contact.e=true is not a number"),
    (["table", "--D", "4", "--config", "bad_density.toml"], "is not a positive number"),
    (["table", "--D", "4", "--config", "neg_density.toml"], "is not a positive number"),
    # extreme values inside what used to be the ranges
    (["table", "--D", "4", "--set", "ball.radius=1e308"], "ball.radius=1e+308 is out of range"),
    (["table", "--D", "4", "--set", "finger.speed=1e308"], "finger.speed=1e+308 is out of range"),
    (["table", "--target", "cylinder", "--set", "cylinder.mass=1e308"], "out of range"),
    (["table", "--D", "4", "--set", "drop.height=1e308"], "drop.height=1e+308 is out of range"),
    (["table", "--D", "1e308"], "cannot knock the ball there"),
    # unchecked or empty options
    (["plot", "sensitivity", "--alpha", "nan", "-o", "s.png"], "not finite"),
    (["plot", "sensitivity", "--alpha", "1e308", "-o", "s.png"], "out of range"),
    (["sweep", "--D", "6", "--vary", "q1d_offset=200", "--out", "x.jsonl"], "out of range"),
    (["sweep", "--target", "cylinder", "--vary", "strike_offset_ms=90", "--out", "x.jsonl"],
     "out of range"),
    (["table", "--D", ""], "empty entry"),
    (["table", "--D", "4", "--model", ""], "is not a ball model"),
    (["table", "--D", "4", "--set", "contact.mu=0.3", "--set", "contact.mu=0.4"], "given twice"),
    (["fit", "--free", ""], "names no parameter"),
    (["sweep", "--D", "6,6", "--trials", "1", "--out", "x.jsonl"], "given twice"),
    (["sweep", "--D", "1:20:0.001", "--vary", "vision.noise_px=0:9:0.0001", "--out", "x.jsonl"],
     "at most"),
    # comparing strategy and controls in a log
    (["sweep", "--D", "6", "--compare", "alpha_d=0", "--out", "x.jsonl"], "reads a log"),
    (["sweep", "--summary", "notes.txt", "--compare", "alpha_d"], "not KEY=VALUE"),
    (["sweep", "--summary", "notes.txt", "--compare", "alpha_d=abc"], "not a number"),
    (["sweep", "--summary", "notes.txt", "--compare", "alpha_d=nan"], "not a finite number"),
    (["sweep", "--summary", "notes.txt", "--compare", "alpha_d=0", "--choose-alpha"],
     "exclude each other"),
    (["sweep", "--summary", str(FIGURES / "ball-noise.jsonl"), "--against", "missing.jsonl"],
     "does not exist"),
    (["sweep", "--D", "6", "--against", "x.jsonl", "--out", "x.jsonl"], "reads a log"),
    (["sweep", "--summary", "notes.txt", "--against", "x.jsonl", "--compare", "alpha_d=0"],
     "exclude each other"),
    (["sweep", "--summary", str(FIGURES / "ball-noise.jsonl"), "--against",
      str(FIGURES / "ball-latency.jsonl")], "vary different keys"),
    (["sweep", "--summary", str(FIGURES / "ball-noise.jsonl"), "--against",
      str(FIGURES / "cylinder-scatter.jsonl")], "different targets"),
    # strategy files that cannot be used, and the new switches
    (["validate", "--D", "3", "--strategy", "unknown_key.toml"], "unknown key 'speed'"),
    (["validate", "--D", "3", "--strategy", "cyl_strategy.toml"], "not for --target ball"),
    (["validate", "--D", "3", "--strategy", "other_setup.toml"], "designed for other parameters"),
    (["validate", "--D", "3", "--strategy", "torn.toml"], "not valid TOML"),
    (["validate", "--D", "3", "--strategy", "no_choice.toml"], "missing key 'choice'"),
    (["validate", "--target", "cylinder", "--theta", "50", "--strategy", "bad_action.toml"],
     "is not one of strike, plain"),
    (["validate", "--D", "4", "--strategy", "other_setup.toml", "--set", "ball.mass=0.05"],
     "no choice at D=4 cm"),
    (["validate", "--D", "3", "--strategy", "notes.txt"], "not valid TOML"),
    (["validate", "--D", "3", "--strategy", "missing.toml"], "does not exist"),
    (["validate", "--D", "3", "--strategy", "fifo.toml"], "not a regular file"),
    (["sweep", "--D", "3", "--strategy", "other_setup.toml", "--set", "ball.mass=0.05",
      "--vary", "alpha_d=0:10:10", "--out", "x.jsonl"], "do not --vary alpha_d"),
    (["sweep", "--D", "3", "--strategy", "cyl_strategy.toml", "--out", "x.jsonl"],
     "not for --target ball"),
    (["sweep", "--D", "6", "--vary", "passive=0.5", "--out", "x.jsonl"], "a switch, 0 (off) or 1"),
    (["sweep", "--D", "6", "--vary", "whole_hand=2", "--out", "x.jsonl"], "a switch, 0 (off) or 1"),
    (["table", "--D", "4", "--set", "hand.pad_width=-0.01"], "valid range [0, 0.1] m"),
    (["validate", "--D", "4", "--set", "hand.pad_width=0.5"], "valid range [0, 0.1] m"),
    (["sweep", "--D", "6", "--vary", "passive=0:1:1", "--vary", "q1d_offset=10",
      "--out", "x.jsonl"], "a passive catch has no knock"),
    (["sweep", "--target", "cylinder", "--vary", "plain=1", "--vary", "open_hand=1",
      "--out", "x.jsonl"], "cannot close plainly and stay open"),
    (["table", "--D", "4", "--set", "hand.palm=0.5"], "valid range {0, 1}"),
    (["design", "--D", "3", "--out", "strategy.txt"], "ends in .toml"),
    (["design", "--D", "3", "--out", "missing/s.toml"], "does not exist"),
    (["design", "--target", "cylinder", "--alphas", "0", "--out", "s.toml"], "for --target ball"),
    (["design", "--D", "3", "--alphas", "0,0", "--out", "s.toml"], "given twice"),
    # writing where it must not, or cannot
    (["plot", "q1d-D", "-o", "missing/q.png"], "does not exist"),
    (["plot", "q1d-D", "-o", "notes.txt/q.png"], "cannot write"),  # a file, not a folder
    (["hand", "--urdf", "notes.txt/h.urdf"], "cannot write"),
    # a FIFO (like a device) is not replaced by the file, nor written to
    (["plot", "q1d-D", "-o", "fifo.png"], "not a regular file"),
    (["hand", "--urdf", "fifo.urdf"], "not a regular file"),
    # the second engine
    (["validate", "--D", "6", "--engine", "ode"], "'--engine': 'ode' is not one of"),
    (["validate", "--D", "6", "--engine", "mujoco", "--vision", "ideal", "--gui"],
     "--gui needs an engine with a window (pybullet, pybullet-fine, pybullet-tiled)"),
    (["validate", "--D", "6", "--engine", "mujoco", "--vision", "ideal", "--frames", "f"],
     "--frames needs an engine that films any camera (pybullet"),
    (["referee", "--engine", "pybullet,ode"], "unknown engine; available: pybullet, mujoco"),
    (["referee", "--engine", "mujoco,mujoco"], "given twice"),
    (["referee", "--target", "cylinder", "--alpha", "10"], "--alpha is for --target ball"),
    (["referee", "--D", "30"], "out of range"),
    (["referee", "--set", "mujoco.contact_ms=0"], "mujoco.contact_ms is now contact.duration"),
    (["validate", "--engine", "mujoco", "--vision", "ideal", "--set", "contact.duration=1e-6"],
     "--engine mujoco simulates contact times of 0.05-10 ms"),
    (["validate", "--engine", "drake", "--vision", "ideal", "--set", "cylinder.duration=0.05"],
     "--engine drake simulates contact times of 0.05-10 ms"),
    (["validate", "--D", "4", "--set", "hand.rotor_armature=1"], "use --engine mujoco"),
    (["sweep", "--D", "4", "--vary", "hand.rotor_armature=0:1:1", "--out", "x.jsonl"],
     "which a URDF and pybullet cannot hold"),
    (["hand", "--urdf", "h.urdf", "--set", "hand.rotor_armature=1"], "use --engine mujoco"),
    (["referee", "--set", "hand.rotor_armature=1"], "use --engine mujoco"),
    # the finger's own dynamics, the contact's duration, the models compared
    (["export", "--lang", "c", "--model", "compliant", "-o", "x.h"],
     "'compliant' is not one of 'coulomb', 'paper', 'routh', 'stronge'"),
    (["export", "--lang", "c", "--model", "compliant", "-o", "x.h"],
     "'compliant' is not one of 'coulomb', 'paper'"),
    (["table", "--D", "4", "--model", "compliant", "--set", "contact.duration=0"],
     "contact.duration=0 is out of range"),
    (["plot", "alpha-q1", "--model", "paper,nope", "-o", "a.png"], "'nope' is not a ball model"),
    (["plot", "alpha-q1", "--model", "routh,routh", "-o", "a.png"], "names a model twice"),
    (["fit", "--grid", "contact.mu=0.1:0.3:0.1", "--compare", "nope"], "'nope' is not one of"),
    (["referee", "--summary", "notes.txt"], "is not a `catchplan referee --format json`"),
    (["referee", "--summary", "missing.json"], "does not exist"),
]


@pytest.mark.parametrize("args,fragment", CASES, ids=[" ".join(a)[:60] for a, _ in CASES])
def test_hostile_input_is_one_line_and_status_2(runner, files, args, fragment):
    def contents():  # a sweep's empty writer-lock file (LOG.lock) may stay behind
        return {p.name: p.read_bytes() for p in files.iterdir()
                if p.is_file() and not p.name.endswith(".lock")}

    before = contents()
    assert_bad_input(run(runner, *args), fragment)
    assert contents() == before  # nothing written, nothing lost


def test_a_figure_is_not_drawn_over_its_own_log(runner, tmp_path):
    log = Path(__file__).resolve().parents[2] / "figures" / "ball-noise.jsonl"
    copy = tmp_path / "log.jsonl"
    copy.write_bytes(log.read_bytes())
    assert_bad_input(run(runner, "plot", "success-map", str(copy), "-o", str(copy)),
                     "drawn from")
    assert copy.read_bytes() == log.read_bytes()


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_a_full_disk_on_stdout_is_one_line():
    with open("/dev/full", "w") as full:
        r = subprocess.run([str(EXE), "table", "--D", "4"], stdout=full, stderr=subprocess.PIPE,
                           text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip() == "catchplan: error: cannot write the output: No space left on device"


@pytest.mark.parametrize("args", [["validate", "--D", "6", "--vision", "ideal", "--engine", "mujoco"],
                                  ["referee", "--D", "6", "--alpha", "0"]], ids=["validate", "referee"])
def test_the_second_engine_without_mujoco_says_what_to_install(tmp_path, args):
    code = ("import sys; sys.modules['mujoco'] = None\n"
            f"from catchplan.cli import main\nmain({args!r})")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                       cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip() == (
        "catchplan: error: --engine mujoco needs the mujoco package, which is not installed: "
        "pip install 'catchplan[mujoco]'")


def test_mujoco_without_a_renderer_refuses_rendered_vision_in_one_line(tmp_path):
    """Where MuJoCo's offscreen renderer cannot open (here: a GL backend that is not
    installed), rendered vision in --engine mujoco is one line, exit 2, before any trial."""
    import os

    env = {**os.environ, "MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"}
    code = "from catchplan.cli import main\nmain(['validate', '--D', '6', '--engine', 'mujoco'])"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                       cwd=tmp_path, env=env)
    if r.returncode == 0:
        pytest.skip("OSMesa renders on this machine")
    assert r.returncode == 2 and r.stdout == ""
    err = r.stderr.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith("catchplan: error: rendered vision in --engine mujoco needs MuJoCo's "
                          "offscreen renderer, which does not open here (MUJOCO_GL=osmesa")
    assert err.endswith("use --vision ideal")


def test_the_simulator_without_pybullet_says_what_to_install(tmp_path):
    code = ("import sys; sys.modules['pybullet'] = None\n"
            "from catchplan.cli import main\nmain(['validate', '--D', '6', '--vision', 'ideal'])")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                       cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip() == ("catchplan: error: the simulator needs pybullet, which is not "
                                "installed: pip install 'catchplan[sim]'")


@pytest.mark.parametrize("args", [
    ["table", "--D", "4", "--alpha", "0", "--model", "compliant", "--set", "contact.e=0.15"],
    ["table", "--D", "4", "--alpha", "0", "--model", "compliant", "--set", "contact.e=0"],
    ["table", "--target", "cylinder", "--theta", "30", "--set", "cylinder.e=0"],
    ["table", "--target", "cylinder", "--theta", "30", "--set", "cylinder.e=0.1"],
], ids=["ball e 0.15", "ball e 0", "cylinder e 0", "cylinder e 0.1"])
def test_a_small_restitution_is_in_the_compliant_models_range(runner, args):
    """Restitutions the parameters allow but the no-pull contact's first bracket did not
    hold (a traceback once): the compliant models answer, with finite numbers."""
    r = run(runner, *args, "--format", "json")
    assert r.exit_code == 0, r.output
    import json

    row = json.loads(r.stdout)["rows"][0]
    key = "q1d_deg" if "--D" in args else "omega_compliant_rad_s"
    assert isinstance(row[key], float) and row[key] == row[key]


@pytest.mark.parametrize("args", [["models"], ["table", "--D", "4"], ["params"],
                                  ["referee", "--summary", "figures/referee-ball.json"],
                                  ["design", "--D", "6", "--out", "never.toml"]])
def test_a_closed_stdout_is_one_line_and_status_2_before_any_work(args, tmp_path):
    """Every command, with its standard output closed by the shell (``>&-``): one line on
    stderr, exit status 2, and nothing done (design writes no strategy)."""
    import shlex

    exe = Path(sys.executable).with_name("catchplan")
    root = Path(__file__).resolve().parents[2]
    cmd = " ".join(shlex.quote(a) for a in [str(exe), *args]) + " >&-"
    r = subprocess.run(["bash", "-c", cmd], cwd=root if args[0] == "referee" else tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines() == [
        "catchplan: error: cannot write the output: standard output is closed"], r.stderr
    assert not (tmp_path / "never.toml").exists()


CLASHES = [
    # an output that is one of the command's inputs
    (["design", "--D", "6", "--config", "cfg.toml", "--out", "cfg.toml"],
     "--out 'cfg.toml' is also the --config file"),
    (["export", "--lang", "c", "--config", "cfg.toml", "-o", "cfg.toml"],
     "-o 'cfg.toml' is also the --config file"),
    (["hand", "--config", "cfg.toml", "--urdf", "cfg.toml"], "--urdf 'cfg.toml' is also the --config file"),
    (["hand", "--config", "cfg.toml", "--mjcf", "./sub/../cfg.toml"], "is also the --config file"),
    (["hand", "--config", "cfg.toml", "--urdf", "link.toml"], "is also the --config file"),  # a symlink
    (["fit", "--config", "cfg.toml", "--write", "cfg.toml"], "--write 'cfg.toml' is also the --config"),
    # two outputs on one path
    (["hand", "--urdf", "h.urdf", "--mjcf", "h.urdf"], "--urdf and --mjcf name one file"),
]


@pytest.mark.parametrize("args,fragment", CLASHES,
                         ids=[" ".join(c[0]) for c in CLASHES])
def test_an_output_on_an_input_or_another_output_is_refused_before_any_work(
        runner, tmp_path, args, fragment):
    """The class of a path that one command both reads and writes, or writes twice: refused
    in one line, exit 2, every input left as it was and nothing written."""
    from catchplan.params import load, to_toml

    cfg = tmp_path / "cfg.toml"
    cfg.write_text(to_toml(load()))
    (tmp_path / "sub").mkdir()
    (tmp_path / "link.toml").symlink_to(cfg)
    before = cfg.read_bytes()
    assert_bad_input(run(runner, *args), fragment)
    assert cfg.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cfg.toml", "link.toml", "sub"]


def _referee_docs(tmp_path: Path) -> dict[str, Path]:
    """Bad referee documents, each of one kind, made from a committed one."""
    import json

    good = json.loads((FIGURES / "referee-ball.json").read_text())
    out = {}

    def doc(name: str, change) -> None:
        d = json.loads(json.dumps(good))
        change(d)
        out[name] = tmp_path / f"{name}.json"
        out[name].write_text(json.dumps(d))

    doc("no-engine", lambda d: d["records"][0].pop("engine"))
    doc("no-error", lambda d: d["records"][1].pop("error"))
    doc("string-number", lambda d: d["records"][2].update(alpha_meas_deg="7"))
    doc("string-error", lambda d: d["records"][2]["error"].update(routh="big"))
    doc("other-target", lambda d: d.update(target="planet"))
    doc("no-records", lambda d: d.update(records=[]))
    os.mkfifo(tmp_path / "fifo.json")
    out["fifo"] = tmp_path / "fifo.json"
    out["device"] = Path("/dev/zero")
    out["folder"] = tmp_path
    big = tmp_path / "big.json"
    with open(big, "wb") as fh:
        fh.truncate((64 << 20) + 1)  # sparse: costs no disk
    out["oversize"] = big
    return out


REFEREE_BAD = {"no-engine": "engine is missing", "no-error": "has no error",
               "string-number": "alpha_meas_deg is not a number",
               "string-error": "error is not a number per model",
               "other-target": "not one the referee runs", "no-records": "no records",
               "fifo": "not a regular file", "device": "not a regular file",
               "folder": "is a directory", "oversize": "is over 64 MiB"}


@pytest.mark.parametrize("kind", sorted(REFEREE_BAD))
@pytest.mark.parametrize("command", [["referee", "--summary"], ["referee", "--cases", "--summary"],
                                     ["plot", "referee", "-o", "r.png"]],
                         ids=["summary", "cases", "plot"])
def test_every_referee_document_reader_takes_regular_files_of_its_shape(runner, tmp_path, kind,
                                                                        command):
    """A FIFO or a device is never opened (no hang, no 24 GB read), a file over the cap is
    not read, and a document of another shape is one line naming what is wrong."""
    docs = _referee_docs(tmp_path)
    assert_bad_input(run(runner, *command, str(docs[kind])), REFEREE_BAD[kind])
    assert not (tmp_path / "r.png").exists()


REPEATED = [["validate", "--D", "6", "--engine", "mujoco", "--engine", "pybullet"],
            ["sweep", "--summary", str(FIGURES / "ball-alpha.jsonl"), "--compare", "alpha_d=0",
             "--compare", "alpha_d=-20"],
            ["table", "--D", "4", "--D", "6"],
            ["table", "--D=4", "--model", "paper", "--model=routh"],
            ["referee", "--engine", "pybullet", "--engine", "mujoco"],
            ["export", "-o", "a.h", "--output", "b.h"],
            ["design", "--D", "6", "--out", "a.toml", "--out", "b.toml"],
            ["plot", "alpha-q1", "-o", "a.png", "-o", "b.png"]]


@pytest.mark.parametrize("args", REPEATED, ids=[" ".join(a)[:50] for a in REPEATED])
def test_an_option_of_one_value_given_twice_is_refused_not_half_kept(runner, tmp_path, args):
    """Click keeps the last of a repeated single-valued option without a word; every
    command refuses it instead, before any work (nothing is written)."""
    flag = next(a.split("=")[0] for i, a in enumerate(args)
                if a.startswith("-") and any(b.split("=")[0] == a.split("=")[0]
                                             or _same_option(a, b) for b in args[i + 1:]))
    res = run(runner, *args)
    assert_bad_input(res, "is given twice; it takes one value")
    assert flag.lstrip("-") in res.stderr or "--output" in res.stderr
    assert not list(tmp_path.iterdir())


def _same_option(a: str, b: str) -> bool:
    return {a.split("=")[0], b.split("=")[0]} == {"-o", "--output"}


def test_the_same_flag_twice_or_a_list_is_not_a_repeat(runner):
    """A switch given twice asks for the same thing; --set takes many."""
    assert run(runner, "table", "--D", "4", "--set", "contact.e=0.7", "--set",
               "contact.mu=0.3").exit_code == 0
    assert run(runner, "table", "--D", "4", "--sensitivity", "--sensitivity").exit_code == 0


@pytest.mark.parametrize("extra", [["--D", "4"], ["--alpha", "0"], ["--strategy", "s.toml"],
                                   ["--model", "coulomb"], ["--trials", "3"], ["--seed", "5"],
                                   ["--vision", "ideal"], ["--set", "contact.e=0.7"],
                                   ["--passive"], ["--whole-hand"], ["--target", "ball"]])
def test_options_a_replay_would_ignore_are_refused(runner, extra):
    """--replay runs the logged trial as it was: an option that says what the trial is
    would be ignored, so it is refused, naming itself."""
    res = run(runner, "validate", "--replay", str(FIGURES / "ball-knock.jsonl"), "--line", "1",
              *extra)
    assert_bad_input(res, f"{extra[0]} does not go with --replay")


def test_the_sensitivity_table_takes_columns_and_delta_needs_it(runner):
    res = run(runner, "table", "--D", "4", "--sensitivity", "--columns", "key,dq1d_dp_deg")
    assert res.exit_code == 0
    head = res.stdout.splitlines()[1].split()
    assert head == ["key", "dq1d_dp_deg"]
    assert_bad_input(run(runner, "table", "--D", "4", "--delta", "2"),
                     "--delta is the U_alpha tolerance of --sensitivity")


def test_an_infinite_bound_reads_as_open():
    """'not finite' with a range that shows inf closed contradicted itself."""
    res = run(CliRunner(), "table", "--D", "inf")
    assert_bad_input(res, "--D 'inf' is not finite; valid range [0, inf) cm")


def test_validate_records_the_step_it_ran_at(runner):
    """--substeps changes the result, so the text's header and the JSON say it."""
    import json

    res = run(runner, "validate", "--D", "6", "--vision", "ideal", "--substeps", "8")
    assert res.exit_code == 0 and "engine pybullet at 8 steps a tick" in res.stdout
    doc = json.loads(run(runner, "validate", "--D", "6", "--vision", "ideal", "--substeps", "8",
                         "--format", "json").stdout)
    assert doc["substeps"] == 8
    default = json.loads(run(runner, "validate", "--D", "6", "--vision", "ideal",
                             "--format", "json").stdout)
    assert default["substeps"] is None  # the engine's own, which records name by the engine


RESUMES = [
    (["--D", "6"], "is a cell of another grid (it varies D_cm, passive; this sweep varies D_cm)"),
    (["--D", "6", "--vary", "passive=0:1:1", "--set", "contact.mu=0.3"],
     "another parameter contact.mu (0.2 there, 0.3 here)"),
    (["--D", "6", "--vary", "passive=0:1:1", "--model", "coulomb"], "another model (routh there"),
    (["--D", "6", "--vary", "passive=0:1:1", "--seed", "3"], "another --seed"),
    (["--D", "6", "--vary", "passive=0:1:1", "--vision", "render"], "another vision (ideal there"),
]


@pytest.fixture(scope="module")
def passive_log(tmp_path_factory):
    """A finished sweep log over D = 6 cm and the passive control (ideal vision, 1 trial)."""
    path = tmp_path_factory.mktemp("resume") / "p.jsonl"
    res = run(CliRunner(), "sweep", "--D", "6", "--vary", "passive=0:1:1", "--trials", "1",
              "--vision", "ideal", "--out", str(path))
    assert res.exit_code == 0, res.output
    return path.read_bytes()


@pytest.mark.parametrize("args,fragment", RESUMES, ids=[" ".join(a) for a, _ in RESUMES])
def test_a_resume_into_a_log_of_another_sweep_is_refused_naming_what_differs(
        runner, tmp_path, passive_log, args, fragment):
    """The class of resuming a log written by another grid, set-up or seed: refused in one
    line naming the log and what differs, the log left as it was (nothing appended)."""
    log = tmp_path / "p.jsonl"
    log.write_bytes(passive_log)
    extra = [] if "--vision" in args else ["--vision", "ideal"]
    res = run(runner, "sweep", *args, *extra, "--trials", "1", "--out", str(log))
    assert_bad_input(res, fragment)
    assert str(log) in res.stderr
    assert log.read_bytes() == passive_log


def test_a_summary_of_logs_put_together_is_refused(runner, tmp_path, passive_log):
    """Two sweeps' lines in one file are not one sweep's cells: --summary says where."""
    import json

    lines = passive_log.decode().splitlines()
    other = json.loads(lines[1])
    other["setup"]["model"] = "coulomb"
    mixed = tmp_path / "mixed.jsonl"
    mixed.write_text(lines[0] + "\n" + json.dumps(other) + "\n")
    assert_bad_input(run(runner, "sweep", "--summary", str(mixed)),
                     "line 2 has another model (coulomb there, routh on line 1)")


STRATEGY_VALUES = [
    ("ball", "alpha_d_deg = -20.0", "alpha_d_deg = 1e308", "alpha_d_deg=1e+308 is out of range"),
    ("ball", "alpha_d_deg = -20.0", "alpha_d_deg = nan", "alpha_d_deg=nan is out of range"),
    ("ball", "D_cm = 3.0", "D_cm = -2.0", "D_cm = -2 is out of range"),
    ("ball", "rate = 0.9", "rate = -3.0", "rate = -3 is out of range"),
    ("ball", "caught = 9", "caught = 99", "caught 99, unreachable 0 of 10 trials cannot be"),
    ("ball", "seeds = [0,", "seeds = [-1,", "a seed is negative"),
    ("ball", 'preset = "namiki2004"', 'preset = "other2020"', "preset 'other2020' is not one of"),
    ("ball", 'model = "routh"', 'model = "bogus"', "model 'bogus' is not a ball model"),
    ("ball", 'model = "routh"', 'model = "cascade"', "model 'cascade' is not a ball model"),
    ("ball", 'vision = "render"', 'vision = "xray"', "vision 'xray' is not one of render, ideal"),
    ("ball", "confirm_trials = 10", "confirm_trials = 0", "confirm_trials = 0 is out of range"),
    ("cylinder", "strike_offset_ms = 0.0", "strike_offset_ms = nan",
     "strike_offset_ms=nan is out of range"),
    ("cylinder", "root_speed_rad_s = 25.0", "root_speed_rad_s = nan",
     "root_speed_rad_s=nan is out of range"),
    ("cylinder", "root_speed_rad_s = 25.0", "root_speed_rad_s = 1e308",
     "root_speed_rad_s=1e+308 is out of range"),
    ("cylinder", "root_speed_rad_s = 25.0", "root_speed_rad_s = -1e308",
     "root_speed_rad_s=-1e+308 is out of range"),
    ("cylinder", "theta_deg = 50.0", "theta_deg = 95.0", "theta_deg = 95 is out of range"),
]


@pytest.mark.parametrize("target,good,bad,fragment", STRATEGY_VALUES,
                         ids=[b for _, _, b, _ in STRATEGY_VALUES])
@pytest.mark.parametrize("command", ["validate", "sweep"])
def test_every_number_of_a_strategy_file_passes_its_options_range(runner, tmp_path, target, good,
                                                                   bad, fragment, command):
    """A strategy file's values are held to the ranges of the options they stand for (and
    its counts to what counts can be), by every command that reads one."""
    text = _strategy_text(target)
    assert good in text, good
    path = tmp_path / "s.toml"
    path.write_text(text.replace(good, bad, 1))
    axis = ["--D", "3"] if target == "ball" else ["--target", "cylinder", "--theta", "50"]
    extra = ["--out", str(tmp_path / "s.jsonl")] if command == "sweep" else []
    assert_bad_input(run(runner, command, *axis, "--strategy", str(path), *extra), fragment)
    assert not (tmp_path / "s.jsonl").exists()


def test_validate_plans_with_the_strategys_own_model(runner, tmp_path):
    """A strategy designed with coulomb runs coulomb when --model is not given (it ran the
    default routh); --model another is refused as before."""
    import json

    path = tmp_path / "s.toml"
    path.write_text(_strategy_text("ball").replace('model = "routh"', 'model = "coulomb"'))
    doc = json.loads(run(runner, "validate", "--D", "3", "--vision", "ideal", "--strategy",
                         str(path), "--format", "json").stdout)
    assert doc["model"] == "coulomb"  # the trials were planned by it
    assert_bad_input(run(runner, "validate", "--D", "3", "--strategy", str(path), "--model",
                         "routh"), "was designed with model coulomb, not routh")


def test_a_design_that_confirms_nothing_writes_no_strategy(runner, tmp_path):
    """Candidates that never catch (alpha_d 80 and 85 deg): the design says so in one line,
    exits 2 and writes no strategy file; its logs stay, to resume or inspect."""
    out = tmp_path / "none.toml"
    res = run(runner, "design", "--D", "6", "--alphas", "80,85", "--screen-trials", "1",
              "--trials", "2", "--vision", "ideal", "--out", str(out))
    assert res.exit_code == 2
    err = [ln for ln in res.stderr.splitlines() if ln.startswith("catchplan: error:")]
    assert err == ["catchplan: error: no choice is confirmed (each caught nothing on its "
                   "confirming seeds: D = 6 (80: 0/2)); no strategy written"]
    assert not out.exists() and (tmp_path / "none.confirm.jsonl").exists()
    assert all(p.name.startswith(".") for p in tmp_path.glob("*.lock"))  # hidden: .LOG.lock


def test_a_design_rerun_with_fewer_trials_counts_only_its_own(runner, tmp_path):
    """Rerun over its logs with smaller counts, the file holds what it claims: its own
    screening and confirming trials, not the earlier run's extra ones."""
    import json
    import tomllib

    args = ["design", "--D", "6", "--alphas", "-5,0", "--vision", "ideal", "--seed", "4",
            "--out", str(tmp_path / "s.toml")]
    assert run(runner, *args, "--screen-trials", "2", "--trials", "3").exit_code == 0
    res = run(runner, *args, "--screen-trials", "1", "--trials", "2", "--format", "json")
    assert res.exit_code == 0, res.output
    printed = json.loads(res.stdout)  # the JSON envelope: what made it
    assert printed["params"]["contact.e"] and printed["model"] and printed["command"]
    doc = tomllib.loads((tmp_path / "s.toml").read_text())
    (choice,) = doc["choice"]
    assert doc["screen_trials"] == 1 and doc["confirm_trials"] == 2
    assert choice["trials"] == 2 and len(choice["seeds"]) == 2
    assert all(v.endswith("/1") for v in choice["screened"].values()), choice["screened"]


def test_a_choice_that_confirms_worse_than_it_screened_is_named():
    """The file and stderr name a choice that confirmed worse than it screened beyond
    chance (Fisher's exact p < 0.05); one whose counts chance explains is not named: a
    perfect screening and a confirmation with a miss (10/10 against 36/40, p = 0.57) are
    one rate, whatever the confirmation's Wilson interval says of the point 1."""
    from catchplan.validation import design

    assert design._worse("3/3", {"caught": 0, "trials": 10})
    assert design._worse("10/10", {"caught": 5, "trials": 20})
    assert not design._worse("10/10", {"caught": 36, "trials": 40})
    assert not design._worse("10/10", {"caught": 19, "trials": 20})
    assert not design._worse("3/10", {"caught": 10, "trials": 10})  # better, not worse
    assert not design._worse("0/0", {"caught": 1, "trials": 10})
    assert not design._worse("3/3", {"caught": 0, "trials": 2, "unreachable": 2})


@pytest.mark.parametrize("kind", ["fifo", "device-link"])
def test_design_refuses_an_out_it_could_not_write_before_it_runs(runner, tmp_path, kind):
    """A FIFO or a link to /dev/full at --out is refused at once, not after the design has
    run (nothing is screened: no log appears)."""
    out = tmp_path / "s.toml"
    if kind == "fifo":
        os.mkfifo(out)
    else:
        out.symlink_to("/dev/full")
    assert_bad_input(run(runner, "design", "--D", "6", "--out", str(out)), "is not a regular file")
    assert not list(tmp_path.glob("*.jsonl"))


def test_a_replay_names_the_log_and_the_fields_that_differ(runner, tmp_path):
    """A record that replays differently says which fields differ; a line whose set-up the
    code cannot run says which log and line."""
    import json

    line = json.loads((FIGURES / "ball-knock.jsonl").read_text().splitlines()[0])
    line["record"]["q1d_deg"] += 1.0
    edited = tmp_path / "edited.jsonl"
    edited.write_text(json.dumps(line) + "\n")
    res = run(runner, "validate", "--replay", str(edited), "--line", "1")
    assert res.exit_code == 0 and "a DIFFERENT record (q1d_deg differ)" in res.stderr
    line["setup"]["params"]["nope.key"] = 1.0
    bad = tmp_path / "bad.jsonl"
    bad.write_text(json.dumps(line) + "\n")
    assert_bad_input(run(runner, "validate", "--replay", str(bad), "--line", "1"),
                     f"--replay {str(bad)!r} line 1: unknown parameter key 'nope.key'")


def test_json_documents_carry_the_envelope(runner):
    """referee --summary and design's JSON say what made them, as every other document."""
    import json

    doc = json.loads(run(runner, "referee", "--summary", str(FIGURES / "referee-ball.json"),
                         "--format", "json").stdout)
    assert "catchplan" in doc["versions"]
    (s,) = doc["summaries"]
    assert s["model"] and s["preset"] == "namiki2004" and "contact.e" in s["params"]
    doc = json.loads(run(runner, "referee", "--summary", str(FIGURES / "referee-ball.json"),
                         "--cases", "--format", "json").stdout)
    assert "catchplan" in doc["versions"] and doc["summaries"][0]["params"]


@pytest.mark.parametrize("args", [["sweep", "--D", "5,5.0000000001", "--out", "a.jsonl"],
                                  ["sweep", "--D", "6", "--vary", "drop.scatter=0.001,0.0010000001",
                                   "--out", "a.jsonl"],
                                  ["validate", "--target", "cylinder", "--theta", "30,30.0000001"],
                                  ["table", "--D", "4,4.0000000001"],
                                  ["referee", "--alpha", "0,1e-9"]])
def test_values_that_would_print_alike_are_refused(runner, tmp_path, args):
    """Two values of one list closer than the tables' six decimals would print as one row
    twice: refused in one line, before any work."""
    assert_bad_input(run(runner, *args), "would print alike")
    assert not (tmp_path / "a.jsonl").exists()


def test_a_design_resume_refusal_names_the_log_and_what_differs(runner, tmp_path):
    """Rerun over its logs under another set-up, a design says which log and what differs,
    and leaves the log and the strategy file as they were."""
    args = ["design", "--D", "6", "--alphas", "-5,0", "--screen-trials", "1", "--trials", "1",
            "--vision", "ideal", "--out", str(tmp_path / "s.toml")]
    assert run(runner, *args).exit_code == 0
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    res = run(runner, *args, "--set", "contact.mu=0.3")
    assert_bad_input(res, f"the screening log {tmp_path / 's.screen.jsonl'}: line 1 of the log "
                          f"was written by a sweep with another parameter contact.mu (0.2 "
                          f"there, 0.3 here)")
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == before


def test_a_strategy_run_under_other_vision_says_so(runner, tmp_path):
    """An ideal-designed strategy run with rendered vision is a condition, not a set-up: it
    runs, and says so on stderr."""
    path = tmp_path / "s.toml"
    path.write_text(_strategy_text("ball").replace('vision = "render"', 'vision = "ideal"'))
    res = run(runner, "validate", "--D", "3", "--strategy", str(path), "--vision", "render")
    assert res.exit_code == 0
    assert "was designed with vision ideal; it runs with vision render here" in res.stderr


def test_a_resume_under_another_strategy_or_a_narrower_grid_is_refused(runner, tmp_path,
                                                                       passive_log):
    """A log holding cells the new sweep does not (another strategy's alpha_d, a D dropped
    from the list) is not this sweep's: refused, naming the cell; a wider grid over the
    same cells resumes (the log's cells are kept, the new ones added)."""
    log = tmp_path / "p.jsonl"
    log.write_bytes(passive_log)
    res = run(runner, "sweep", "--D", "4", "--vary", "passive=0:1:1", "--trials", "1",
              "--vision", "ideal", "--out", str(log))
    assert_bad_input(res, "line 1 of the log is a cell this sweep does not hold (D_cm = 6")
    assert log.read_bytes() == passive_log
    wider = run(runner, "sweep", "--D", "4,6", "--vary", "passive=0:1:1", "--trials", "1",
                "--vision", "ideal", "--out", str(log))
    assert wider.exit_code == 0 and "resuming" in wider.stderr
    assert log.read_bytes().startswith(passive_log) and len(log.read_text().splitlines()) == 4


def test_a_summary_of_two_grids_put_together_is_refused_not_a_traceback(runner, tmp_path,
                                                                         passive_log):
    """A file that holds cells of two shapes (a log resumed by another grid before that was
    refused): --summary and --compare refuse it in one line (--compare gave a KeyError)."""
    import json

    lines = passive_log.decode().splitlines()
    other = json.loads(lines[0])
    del other["cell"]["passive"]
    mixed = tmp_path / "mixed.jsonl"
    mixed.write_text("\n".join(lines) + "\n" + json.dumps(other) + "\n")
    for extra in ([], ["--compare", "passive=0"]):
        assert_bad_input(run(runner, "sweep", "--summary", str(mixed), *extra),
                         "line 3 is a cell of another grid (it varies D_cm; line 1 varies "
                         "D_cm, passive)")
