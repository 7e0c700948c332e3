"""Drake's restitution falls with the impact speed, and with it at each knock's speed
``compliant`` follows Drake's knock (docs/engines.md; ``experiments/drake_restitution.py``)."""

from __future__ import annotations

import json

import pytest

pytest.importorskip("pydrake", reason="the drake extra is not installed (pip install 'catchplan[drake]')")

from ._experiments import ROOT, experiment

CONVERGED = ROOT / "figures" / "referee-ball-drake-128.json"


@pytest.fixture(scope="module")
def probe():
    return experiment("drake_restitution")


@pytest.fixture(scope="module")
def converged(probe):
    doc = json.loads(CONVERGED.read_text())
    p, substeps = probe.setup(doc)
    return doc, p, substeps


def test_hunt_crossley_restitution_falls_with_the_speed(probe, converged):
    """At the drop's speed the calibrated pair gives contact.e; slower it keeps more,
    faster less (Hunt and Crossley's law; a Kelvin-Voigt contact keeps one e)."""
    _, p, substeps = converged
    assert probe.restitution_at(p, substeps, p.drop.speed) == pytest.approx(p.contact.e, abs=1e-3)
    slow, fast = (probe.restitution_at(p, substeps, v) for v in (3.0, 5.3))
    assert slow > p.contact.e + 0.03 and fast < p.contact.e - 0.02


def test_mujocos_linear_contact_keeps_one_e(probe, converged):
    """The control: MuJoCo's calibrated pair, a linear spring-damper, gives contact.e at
    both speeds."""
    pytest.importorskip("mujoco")
    _, p, _ = converged
    for v in (3.0, 5.3):
        assert probe.mujoco_restitution_at(p, v) == pytest.approx(p.contact.e, abs=1e-3)


def test_with_drakes_e_compliant_follows_the_converged_knock(probe, converged):
    """D = 6 cm, alpha_d = -30 deg, where the one e leaves compliant furthest from
    converged Drake (1.8 deg): with Drake's e at that knock's speed it is within 0.5 deg.
    The control is the one e at the same knock."""
    doc, p, substeps = converged
    rec = next(r for r in doc["records"] if r["D_cm"] == 6.0 and r["alpha_d_deg"] == -30.0)
    row = probe.case(p, substeps, rec)
    assert abs(rec["alpha_meas_deg"] - row["compliant"]) > 1.5
    assert abs(rec["alpha_meas_deg"] - row["compliant_drake_e"]) < 0.5
    assert row["approach_speed_m_s"] < p.drop.speed and row["drake_e"] > p.contact.e


def test_the_committed_document_replays(probe, converged):
    """The committed document's converged cases come back to the bit (two of them)."""
    pytest.importorskip("mujoco")
    doc, p, substeps = converged
    committed = json.loads((ROOT / "figures" / "drake-restitution.json").read_text())
    mine = next(d for d in committed["documents"] if d["document"].endswith(CONVERGED.name))
    drake = [r for r in doc["records"] if r["engine"] == "drake" and r.get("q1_contact_deg") is not None]
    for i in (0, len(drake) - 1):
        assert probe.case(p, substeps, drake[i]) == mine["cases"][i]
