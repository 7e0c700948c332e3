"""Committed records replay bit for bit: a few lines of every committed sweep log and a
record of a committed ``validate`` document, run again with today's code.

A change meant to keep behaviour keeps these; a change of results regenerates the
committed records (figures/README.md has the commands) and these with them.

A model registered after a record was written adds its own prediction to the replayed
record (the fields of :data:`sweep.PER_MODEL`: a value per registered model), and a field added
to the records after it was written is new to it; neither changes anything else: every
field of the committed record, every older model's prediction included, must come back
bit for bit.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from catchplan import params  # noqa: E402
from catchplan.validation import sweep  # noqa: E402
from catchplan.validation.targets import SIM_TARGETS  # noqa: E402

FIGURES = Path(__file__).resolve().parents[2] / "figures"
CONSTRAINTS = Path(__file__).resolve().parents[2] / "constraints.txt"
#: The packages whose builds a record's numbers depend on.
ENGINES = ("numpy", "scipy", "pybullet", "mujoco")


def test_the_installed_engines_are_the_records_builds():
    """The committed records replay only with the builds that made them (constraints.txt,
    which the quick start installs): a replay failure is a change of code only where this
    holds."""
    from importlib import metadata

    pinned = dict(ln.split("==", 1) for ln in CONSTRAINTS.read_text().splitlines()
                  if "==" in ln and not ln.startswith("#"))
    differ = []
    for name in ENGINES:
        try:
            got = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
        if got != pinned[name]:
            differ.append(f"{name} {got} (the records': {pinned[name]})")
    assert not differ, "installed: " + ", ".join(differ) + "; pip install -c constraints.txt"


def _pick(name: str, want) -> list[int]:
    """Line numbers (1-based) of the first lines whose record satisfies each of ``want``."""
    lines, _ = sweep.read_log(FIGURES / name)
    out = []
    for test in want:
        out.append(next(i + 1 for i, ln in enumerate(lines) if test(ln["record"])))
    return out


CASES = [
    ("ball-alpha.jsonl", [lambda r: r["caught"], lambda r: not r["caught"] and "q1d_deg" in r]),
    ("ball-noise.jsonl", [lambda r: r["caught"]]),
    ("ball-latency.jsonl", [lambda r: not r["caught"] and "q1d_deg" in r]),
    ("cylinder-scatter.jsonl", [lambda r: r["strike_dt_ms"] is not None,
                                lambda r: r["fallback"] != ""]),
    ("ball-passive.jsonl", [lambda r: r["rests"] and r["caught"]]),
    ("cylinder-plain.jsonl", [lambda r: r["held_inverted"] and r["strike_dt_ms"] is None]),
    ("ball-knock.jsonl", [lambda r: r.get("finger_at_contact") is not None]),
    ("ball-knock-fine.jsonl", [lambda r: r.get("finger_at_contact") is not None]),
    ("ball-offset.jsonl", [lambda r: not r["caught"] and "q1d_deg" in r]),
    ("cylinder-late.jsonl", [lambda r: r["strike_dt_ms"] is not None]),
    # the axis near +-90 deg, where the estimate joins frames across the seam
    ("cylinder-envelope.jsonl", [lambda r: r["theta_deg"] == -80.0 and not r["caught"]]),
    ("cylinder-lean.jsonl", [lambda r: r["theta_deg"] == 90.0]),
    ("namiki2004-ball.screen.jsonl", [lambda r: not r["caught"] and "q1d_deg" in r]),
    ("namiki2004-ball.confirm.jsonl", [lambda r: r["caught"]]),
    # the knock at the reach edge, and its control that does not knock there
    ("ball-pad-reach-edge.jsonl", [lambda r: r.get("at_reach_edge") and r["caught"],
                                   lambda r: r["reason"] == "no knock"]),
    # the second engine's logs
    ("engines-ball-strategy-mujoco.jsonl", [lambda r: r["caught"], lambda r: not r["caught"]]),
    ("engines-cylinder-mujoco.jsonl", [lambda r: r["strike_dt_ms"] is not None]),
]


def _as_committed(got: dict, want: dict) -> dict:
    """``got`` as the committed record ``want`` has it (:func:`sweep.as_logged`); every
    model ``want`` has must still be there."""
    for key in sweep.PER_MODEL:
        if isinstance(want.get(key), dict) and isinstance(got.get(key), dict):
            assert set(want[key]) <= set(got[key]), key
    return sweep.as_logged(got, want)


def test_a_grown_record_is_the_logged_one_and_names_what_it_adds():
    logged = {"seed": 1, "omega_at_contact_rad_s": {"coulomb": 1.5}, "caught": True}
    got = {"seed": 1, "omega_at_contact_rad_s": {"coulomb": 1.5, "cascade": 1.7},
           "caught": True, "strike_dt_ms": 0.1}
    assert sweep.as_logged(got, logged) == logged
    assert sweep.added_since(got, logged) == ["strike_dt_ms", "omega_at_contact_rad_s.cascade"]
    moved = dict(got, omega_at_contact_rad_s={"coulomb": 1.5000001, "cascade": 1.7})
    assert sweep.as_logged(moved, logged) != logged  # an older model's value moved
    lost = dict(got, omega_at_contact_rad_s={"cascade": 1.7})
    assert sweep.as_logged(lost, logged) != logged  # an older model's value gone


@pytest.mark.parametrize("name,line_no", [(n, k) for n, want in CASES for k in _pick(n, want)])
def test_a_committed_sweep_line_replays_bit_for_bit(name, line_no):
    lines, _ = sweep.read_log(FIGURES / name)
    line = lines[line_no - 1]
    want = line["record"]
    assert _as_committed(sweep.replay(line), want) == want


@pytest.mark.parametrize("theta", [40.0, 60.0])
def test_a_committed_validate_record_replays_bit_for_bit(theta):
    """At 40 deg, and at 60 deg, where the axis estimate sees frames on both sides of
    +-90 deg."""
    doc = json.loads((FIGURES / "cylinder-theta.json").read_text())
    rec = next(r for r in doc["records"] if r["theta_deg"] == theta and r["seed"] == 0)
    sim = SIM_TARGETS.get("cylinder")
    trial = sim.trial(math.radians(theta), rec["seed"], doc["model"], doc["vision"],
                      {"plain": doc["plain"], "open_hand": doc["open_hand"],
                       "strike_offset_ms": doc["strike_offset_ms"]})
    got = json.loads(json.dumps(sim.run(params.load(doc["preset"]), trial).to_json()))
    assert _as_committed(got, rec) == rec
