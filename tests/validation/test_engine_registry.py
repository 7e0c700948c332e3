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
