"""`design --screening sequential`: screening in rounds drops a candidate once it is beaten
beyond chance, runs the same trials (the same records) as the fixed screening for the
trials it runs, in a pool as in serial, and chooses what the fixed screening chooses."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from catchplan.validation import strategy as st
from catchplan.validation import sweep

EXE = Path(sys.executable).with_name("catchplan")
GRID = ["--target", "ball", "--D", "4", "--alphas", "-30,0,20", "--screen-trials", "6",
        "--trials", "2", "--seed", "3", "--vision", "ideal", "--format", "json"]


def _design(folder: Path, *extra: str) -> tuple[Path, dict]:
    out = folder / "s.toml"
    r = subprocess.run([str(EXE), "design", *GRID, *extra, "--out", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    return out, json.loads(r.stdout)


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    seq = _design(tmp_path_factory.mktemp("seq"), "--round-trials", "2", "--workers", "2")
    fixed = _design(tmp_path_factory.mktemp("fixed"), "--screening", "fixed")
    return seq, fixed


def _lines(out: Path) -> dict:
    lines, _ = sweep.read_log(out.with_name("s.screen.jsonl"))
    return {(sweep.cell_key(ln["cell"]), ln["trial"]): ln for ln in lines}


def test_the_losers_leave_after_the_round_that_beats_them(both):
    (seq, doc), (fixed, fdoc) = both
    s, f = st.read(seq), st.read(fixed)
    assert s.screening == "sequential 2" and f.screening == "fixed"
    assert doc["screening"] == "sequential 2"
    # -30 catches at 4 cm (ideal vision), 0 and +20 never: after 2 rounds 0/4 lies beyond
    # chance below 4/4 (upper bound 0.49 < lower 0.51), and the last in play stops there
    assert dict(s.choices[0].screened) == {"-30": "4/4", "0": "0/4", "20": "0/4"}
    assert dict(f.choices[0].screened) == {"-30": "6/6", "0": "0/6", "20": "0/6"}
    assert s.choices[0].fields == f.choices[0].fields == {"alpha_d_deg": -30.0}
    assert "--round-trials 2" in s.command and "--screening fixed" in f.command
    assert tomllib.loads(seq.read_text())["screening"] == "sequential 2"
    assert "screening" not in tomllib.loads(fixed.read_text())  # the fixed rule's file


def test_its_trials_are_the_fixed_screenings_records(both):
    """Sequential in a pool of 2, fixed in serial: every trial the rounds ran is the fixed
    screening's trial, record for record."""
    (seq, _), (fixed, _) = both
    a, b = _lines(seq), _lines(fixed)
    assert len(a) == 12 and len(b) == 18 and set(a) <= set(b)
    for key, ln in a.items():
        assert ln["seed"] == b[key]["seed"] and ln["record"] == b[key]["record"]


def test_a_strategy_files_screening_is_checked(tmp_path, both):
    (seq, _), _ = both
    text = seq.read_text()
    for bad in ('"sequential"', '"sequential 0"', '"rounds 2"', "2"):
        path = tmp_path / "bad.toml"
        path.write_text(text.replace('screening = "sequential 2"', f"screening = {bad}"))
        with pytest.raises(st.StrategyError, match="screening"):
            st.read(path)
