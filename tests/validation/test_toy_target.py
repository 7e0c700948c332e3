"""A third target, written and registered in this file alone, runs through ``validate``,
``sweep`` and ``design`` without a change to any package module.

The toy is a pebble (a 12 mm sphere of the ball's material) dropped 10 cm above the palm at
offset x from the hand centre. Its controller closes R and L onto it once it is below
8 cm; its control, ``--pebble-open``, keeps the hand wide open. It rests by the shared
rules, and is caught, by a rule of its own, if it is still in the hand at the end of the
shared hold test's side window. Independent values: the closing hand holds it on its side (the
side finger it falls against), the open hand lets it slide off the palm, and the design
must choose the closing hand.
"""

from __future__ import annotations

import contextlib
import json
import math
import tomllib
from dataclasses import dataclass, field

import numpy as np
import pytest
from click.testing import CliRunner

pytest.importorskip("pybullet")

from catchplan.cli import cli  # noqa: E402
from catchplan.errors import CatchplanError  # noqa: E402
from catchplan.registry import Registry  # noqa: E402
from catchplan.targets import TARGETS, Axis, Range, Target  # noqa: E402
from catchplan.validation import judge  # noqa: E402
from catchplan.validation.engines.world import Body  # noqa: E402
from catchplan.validation.episode import rounded, run  # noqa: E402
from catchplan.validation.run import rate  # noqa: E402
from catchplan.validation.targets import SIM_TARGETS, Control, StrategySchema, TargetBase  # noqa: E402
from catchplan.validation.targets.ball_control import (CLOSED_POSTURE, PARK_POSTURE,  # noqa: E402
                                                       PASSIVE_POSTURE, WAIT_POSTURE, Command)

RADIUS, MASS = 0.012, 0.01
READY = {**PASSIVE_POSTURE, **WAIT_POSTURE, **PARK_POSTURE}
WIDE = {"R_base": 0.0, "R_root": -1.2, "R_tip": 0.0, "L_base": 0.0, "L_root": -1.2, "L_tip": 0.0,
        **PARK_POSTURE}
CLOSED = {**CLOSED_POSTURE, **PARK_POSTURE}


@dataclass(frozen=True)
class PebbleModel:
    name: str = "none"
    description: str = "the pebble has no impact model (a test's target)"


@dataclass(frozen=True)
class PebbleTrial:
    x: float
    open: bool = False
    seed: int = 0
    vision: str = "ideal"
    engine: str = "pybullet"


@dataclass
class PebbleRecord:
    seed: int
    x: float
    open: bool
    final: list
    caught: bool = False
    rests: bool = False
    held_inverted: bool = False
    reason: str = ""
    frames: list = field(default_factory=list)

    @property
    def axis_value(self) -> float:
        return self.x

    def to_json(self) -> dict:
        return {"seed": self.seed, "x_cm": round(self.x * 100, 10), "open": self.open,
                "caught": self.caught, "rests": self.rests, "held_inverted": self.held_inverted,
                "reason": self.reason, "final_m": [rounded(v) for v in self.final]}


def _region(p):
    return lambda now: bool(abs(now[0]) < p.finger.base and abs(now[1]) < 0.03 and now[2] > 0.0)


class PebbleEpisode:
    """The pebble's pieces of the shared episode loop; it watches the true state."""

    def __init__(self, p, trial: PebbleTrial):
        self.p, self.trial = p, trial
        self.window = judge.Window()
        self.closed = False
        self._rest = None

    def setup(self, world) -> int:
        world.reset_joints(WIDE if self.trial.open else READY)
        self.body = world.add_body(SIM_PEBBLE.body(self.p, (self.trial.x, 0.0, 0.10)))
        return self.body

    def watching(self) -> bool:
        return False

    def capture(self, feed, world, tick, t, state) -> None:
        return None

    def observe(self, obs) -> None:
        return None

    def command(self, world, t):
        if self.trial.open:
            return Command(WIDE, {})
        self.closed = self.closed or world.body_state(self.body)[0][2] < 0.08
        return Command(CLOSED if self.closed else READY, {})

    def film_reference(self):
        return None

    def before_step(self, world):
        return None

    def after_step(self, world, t, touches, state) -> None:
        return None

    def window_end(self, world):
        return 1.2

    def judge_rest(self, world, body) -> bool:
        pos, _, lin, _ = world.body_state(body)
        w = self.window
        finished = w.is_over(world.t) and bool(w.samples)
        ev = judge.Evidence(w, finished, pos, w.speed if finished else float(np.linalg.norm(lin)),
                            acted=True)
        rules = judge.Judgement((judge.ABOVE, judge.FINISHED, judge.inside(_region(self.p)),
                                 judge.TOUCHING, judge.AT_REST), SIM_PEBBLE.rule)
        self._rest = (rules(ev), pos)
        return self._rest[0].caught

    def acted(self) -> bool:
        return self.closed

    def grasp_region(self, world):
        return _region(self.p)

    def record(self, world, body, feed, shots, hold) -> PebbleRecord:
        if self._rest is None:
            self.judge_rest(world, body)
        verdict, pos = self._rest
        rec = PebbleRecord(self.trial.seed, self.trial.x, self.trial.open,
                           [float(v) for v in pos], rests=verdict.caught, reason=verdict.reason)
        # the pebble's own hold rule: still in the region at the end of the side window
        # (a toy needs no two fingers; the shared rule asks for them)
        side = hold.side.samples if hold is not None else []
        rec.caught = bool(rec.rests and side and _region(self.p)(side[-1].after))
        if rec.rests and not rec.caught:
            rec.reason = "left the hand on its side"
        return rec


class PebbleTarget(TargetBase):
    name = "pebble"
    rule = ("at 1.1-1.2 s the pebble rests between the side fingers' bases; with the hand turned "
            "onto its side it is still there")
    controls = (Control("pebble_open", "--pebble-open", False,
                        help="the hand stays wide open (a control)."),)
    specials = {"pebble_open": Control("pebble_open", "--vary pebble_open", 0.0, 0.0, 1.0,
                                       switch=True)}
    trial_columns = ("x_cm", "seed", "open", "caught", "rests", "reason")
    strategy = StrategySchema("pebble_open", {"hand": str}, candidates=(0.0, 1.0),
                              tiebreak="closes", tiebreak_text="the closing hand")

    def body(self, p, position, orientation=(0.0, 0.0, 0.0, 1.0), velocity=(0.0, 0.0, 0.0)):
        return Body("sphere", (RADIUS,), MASS, (0.4 * MASS * RADIUS ** 2,) * 3, p.contact.e,
                    p.contact.mu, tuple(position), velocity=tuple(velocity))

    def material(self, p):
        return p.contact.e, p.contact.mu

    def trial(self, value, seed, model, vision, controls):
        return PebbleTrial(value, bool(controls.get("pebble_open")), seed, vision)

    def run(self, p, trial, substeps=None, gui=False, frames=False, until_acted=False):
        rng = np.random.default_rng(trial.seed)
        return run(p, PebbleEpisode(p, trial), rng, trial.vision, substeps=substeps, gui=gui,
                   frames=frames, engine=trial.engine, until_acted=until_acted)

    def from_cell(self, cell, job):
        return PebbleTrial(cell["x_cm"] / 100, bool(cell.get("pebble_open", 0.0)), job.seed,
                           job.vision)

    def check(self, controls, values, p, model) -> None:
        return None

    def summarize(self, records):
        return rate(records)

    def variant(self, controls, model) -> str:
        return "open hand" if controls.get("pebble_open") else "closing hand"

    def header(self, controls, model) -> str:
        return f"pebble, {self.variant(controls, model)}"

    def cell_columns(self, model):
        return ("x_cm", "trials", "caught", "rate", "wilson95_low", "wilson95_high")

    def cell_value(self, value) -> float:
        return value * 100

    def tiebreak(self, p, model, value, candidate) -> float:
        return 0.0 if candidate else 1.0

    def choice_fields(self, p, model, value, candidate) -> dict:
        return {"hand": "open" if candidate else "close"}

    def check_choice(self, fields, where) -> None:
        if fields["hand"] not in ("open", "close"):
            raise CatchplanError(f"{where}: hand {fields['hand']!r} is not open or close")

    def choice_cell(self, fields):
        return {"pebble_open": 1.0 if fields["hand"] == "open" else 0.0}

    def choice_controls(self, fields):
        return {"pebble_open": fields["hand"] == "open"}

    def describe_choice(self, fields) -> str:
        return f"hand {fields['hand']}"

    def candidate_label(self, candidate) -> str:
        return "open" if candidate else "close"


def _no_table(values, p, model, **options):
    raise CatchplanError("the pebble has no design table")


MODELS: Registry = Registry("pebble model")
MODELS.register(PebbleModel())
CORE = Target("pebble", "a pebble dropped into the hand (a test's target)",
              Axis("x_cm", "--x", "cm", "the pebble's drop offset along x", Range(-2.0, 2.0),
                   Range(-2.0, 2.0), default="0"),
              MODELS, "none", _no_table, lambda models: ())
SIM_PEBBLE = PebbleTarget()


@contextlib.contextmanager
def registered():
    with TARGETS.registered(CORE), SIM_TARGETS.registered(SIM_PEBBLE):
        yield


def _invoke(*args):
    r = CliRunner().invoke(cli, list(args))
    assert r.exit_code == 0, r.output
    return r.stdout


def test_validate_runs_the_toy_and_its_control_fails():
    with registered():
        closing = json.loads(_invoke("validate", "--target", "pebble", "--x", "0,0.5",
                                     "--format", "json"))
        open_ = json.loads(_invoke("validate", "--target", "pebble", "--x", "0,0.5",
                                   "--pebble-open", "--format", "json"))
        help_text = _invoke("validate", "--help")
    assert [r["caught"] for r in closing["records"]] == [True, True], closing["records"]
    assert [r["caught"] for r in open_["records"]] == [False, False], open_["records"]
    # the open hand's pebble rests on the palm, and slides off it once the hand turns
    assert all(r["rests"] and r["reason"] == "left the hand on its side" for r in open_["records"])
    assert "--pebble-open" in help_text and "--x CM" in help_text
    assert "pebble" not in TARGETS and "pebble" not in SIM_TARGETS
    assert "--pebble-open" not in _invoke("validate", "--help")


def test_sweep_runs_the_toy_and_compares_its_control(tmp_path):
    log = tmp_path / "pebble.jsonl"
    with registered():
        _invoke("sweep", "--target", "pebble", "--x", "0", "--vary", "pebble_open=0:1:1",
                "--trials", "2", "--vision", "ideal", "--out", str(log))
        text = _invoke("sweep", "--summary", str(log), "--compare", "pebble_open=0",
                       "--format", "json")
    lines = [json.loads(s) for s in log.read_text().splitlines()]
    assert len(lines) == 4 and {ln["setup"]["target"] for ln in lines} == {"pebble"}
    by = {ln["cell"]["pebble_open"]: [] for ln in lines}
    for ln in lines:
        by[ln["cell"]["pebble_open"]].append(ln["record"]["caught"])
    assert by == {0.0: [True, True], 1.0: [False, False]}
    (row,) = json.loads(text)["comparisons"]  # the closing hand against the open one
    assert (row["caught"], row["control_caught"]) == (2, 0)


def test_design_chooses_the_closing_hand_and_validate_applies_it(tmp_path):
    out = tmp_path / "pebble.toml"
    with registered():
        _invoke("design", "--target", "pebble", "--x", "0", "--screen-trials", "1",
                "--trials", "2", "--vision", "ideal", "--out", str(out))
        doc = tomllib.loads(out.read_text())
        used = json.loads(_invoke("validate", "--target", "pebble", "--x", "0", "--strategy",
                                  str(out), "--format", "json"))
    (choice,) = doc["choice"]
    assert doc["target"] == "pebble" and choice["hand"] == "close"
    assert choice["screened"] == {"close": "1/1", "open": "0/1"}
    assert choice["caught"] == 2 and math.isclose(choice["rate"], 1.0)
    assert used["records"][0]["caught"] is True and used["strategy"]["choices"] == "0: hand close"
