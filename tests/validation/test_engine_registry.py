"""An engine registered from outside the package is offered by every command that takes one.

The engine here is the test file's own: pybullet's world at 8 steps a tick. Its trials must
be the records of ``--engine pybullet --substeps 8`` bit for bit (the independent value),
its name must appear in the help texts and the figures read its style from the registry.
"""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

pytest.importorskip("pybullet")

from catchplan.cli import cli  # noqa: E402
from catchplan.validation import engines  # noqa: E402
from catchplan.validation.engines import ENGINES, Engine  # noqa: E402
from catchplan.validation.engines.bullet_world import BulletWorld  # noqa: E402


class EightStepBullet(BulletWorld):
    """pybullet at 8 physics steps a 1 ms tick unless told."""

    @classmethod
    def default_substeps(cls, p) -> int:
        return 8


EIGHT = Engine("pybullet-8", lambda: EightStepBullet, "sim",
               "pybullet at 8 steps a tick (a test's engine)", style=("-.", "D"))


def _records(args):
    r = CliRunner().invoke(cli, ["validate", "--D", "6", "--vision", "ideal", "--format", "json",
                                 *args])
    assert r.exit_code == 0, r.output
    return json.loads(r.output)["records"]


def test_validate_runs_an_engine_registered_from_a_test_file():
    with ENGINES.registered(EIGHT):
        mine = _records(["--engine", "pybullet-8"])
        help_text = CliRunner().invoke(cli, ["validate", "--help"]).output
        assert engines.styles()["pybullet-8"] == ("-.", "D")
    assert "pybullet-8" in help_text
    assert "pybullet-8" not in ENGINES
    same = _records(["--engine", "pybullet", "--substeps", "8"])
    default = _records([])
    assert mine == same  # the same physics, so the same record to the bit
    assert mine != default  # the control: 8 steps a tick is not the default's 16


def test_an_unregistered_engine_is_refused_in_one_line():
    r = CliRunner().invoke(cli, ["validate", "--D", "6", "--engine", "pybullet-8"])
    assert r.exit_code == 2
    assert "pybullet-8" in r.output and "Traceback" not in r.output


# --- an engine's own settings ------------------------------------------------------------

from dataclasses import dataclass  # noqa: E402

from catchplan.params import Settings, Source, Spec  # noqa: E402


@dataclass(frozen=True)
class Tuned:
    substeps: float


class TunedBullet(BulletWorld):
    """pybullet whose steps a tick are its own setting, ``tuned.substeps``."""

    @classmethod
    def default_substeps(cls, p) -> int:
        return int(p.group("tuned").substeps)


TUNED = Engine("pybullet-tuned", lambda: TunedBullet, "sim", "pybullet, its steps a setting",
               settings=Settings("tuned", Tuned,
                                 (Spec("tuned.substeps", "1", "steps a tick",
                                       choices=(8.0, 16.0)),),
                                 {"tuned.substeps": (16.0, Source("assumed", "the default"))}))


def test_an_engine_owns_its_settings_and_every_command_reads_them():
    """Registered with the engine, its keys are parameters: ``params`` lists them with
    their source, ``--set`` moves the physics (8 steps a tick give ``--substeps 8``'s records
    to the bit), a value out of range is refused in one line. Unregistered, they are gone."""
    engines.register(TUNED)
    try:
        listed = CliRunner().invoke(cli, ["params"]).output
        tuned8 = _records(["--engine", "pybullet-tuned", "--set", "tuned.substeps=8"])
        tuned16 = _records(["--engine", "pybullet-tuned"])
        bad = CliRunner().invoke(cli, ["validate", "--D", "6", "--engine", "pybullet-tuned",
                                       "--set", "tuned.substeps=12"])
    finally:
        engines.unregister("pybullet-tuned")
    assert "tuned.substeps" in listed and "the default" in listed
    assert tuned8 == _records(["--engine", "pybullet", "--substeps", "8"])
    assert tuned16 == _records([])
    assert tuned8 != tuned16  # the control: the setting moves the physics
    assert bad.exit_code == 2 and "tuned.substeps=12 is out of range" in bad.output
    gone = CliRunner().invoke(cli, ["validate", "--D", "6", "--set", "tuned.substeps=8"])
    assert gone.exit_code == 2 and "unknown parameter key 'tuned.substeps'" in gone.output
    assert "Traceback" not in bad.output + gone.output


def test_settings_that_clash_are_refused_and_leave_nothing_registered():
    from catchplan import params

    clash = Engine("pybullet-clash", lambda: BulletWorld, "sim", "a clash",
                   settings=Settings("clash", Tuned,
                                     (Spec("clash.substeps", "1", "steps", low=1.0),),
                                     {"clash.substeps": (16.0, Source("assumed"))},
                                     folded={"mujoco.contact_ms":
                                             params.FOLDED["mujoco.contact_ms"]}))
    with pytest.raises(ValueError, match="mujoco.contact_ms"):
        engines.register(clash)
    assert "pybullet-clash" not in ENGINES and "clash.substeps" not in params.SPECS
    assert "clash" not in params.SETTINGS


def test_a_mujoco_log_made_before_friction_had_its_own_time_constant_is_another_set_up():
    """A MuJoCo log line that predates ``mujoco.friction_ratio`` (or holds
    ``mujoco.friction_ms = 0``) was run with friction on the contact's own reference: it is
    read at ratio 0 (``Spec.legacy``), so a sweep does not resume it at today's default, and
    its replayed job runs at 0. The control: the committed line resumes, and a pybullet line
    without the key resumes too (another engine's setting)."""
    import json as _json
    from pathlib import Path as _Path

    from catchplan.validation import sweep as _sweep
    from catchplan.validation.sweep import jobs as _jobs

    figures = _Path(__file__).resolve().parents[2] / "figures"
    line = _sweep.read_log(figures / "engines-ball-strategy-mujoco.jsonl")[0][0]
    assert _jobs.same_setup(line["setup"], line["setup"])
    for old in ({}, {"mujoco.friction_ms": 0.0}):
        setup = _json.loads(_json.dumps(line["setup"]))
        setup["params"].pop("mujoco.friction_ratio")
        setup["params"].update(old)
        assert not _jobs.same_setup(setup, line["setup"])
        assert "mujoco.friction_ratio (0.0 there, 1.0 here)" in _jobs.setup_difference(
            setup, line["setup"])
        job = _jobs.job_from_line({**line, "setup": setup})
        assert job.params["mujoco.friction_ratio"] == 0.0
    pb = _sweep.read_log(figures / "engines-ball-strategy-pybullet.jsonl")[0][0]
    setup = _json.loads(_json.dumps(pb["setup"]))
    setup["params"].pop("mujoco.friction_ratio", None)
    assert _jobs.same_setup(setup, pb["setup"])
