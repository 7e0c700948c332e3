"""A model registered from outside the package appears wherever models are listed.

The models here are the test file's own; nothing else in the package is touched. Each is
checked against an independent value: the ball model is ``coulomb`` with the friction
argument zeroed, so its table must equal ``coulomb``'s with ``contact.mu = 0``; the
cylinder model is ``normal`` at twice the impulse, so its omega must be twice ``normal``'s.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import pytest
from click.testing import CliRunner

from catchplan.outputs import plots
from catchplan._generated import ball as gball
from catchplan.ball import ARGS, BALL_MODELS, GeneratedBallModel
from catchplan.cli import cli
from catchplan.cylinder import CYLINDER_MODELS, Strike
from catchplan.registry import Registry, UnknownName
from catchplan.targets import TARGETS

MU = ARGS.index("mu")


def _frictionless(*args):
    args = list(args)
    args[MU] = 0.0 * np.asarray(args[MU])
    return gball.knock_coulomb(*args)


FRICTIONLESS = GeneratedBallModel("frictionless", "coulomb with mu = 0 (a test's model)",
                                  _frictionless, has_stick=True)


@dataclass(frozen=True)
class Doubled:
    """``normal`` at twice the impulse: a cylinder model written from the protocol."""

    name: str = "doubled"
    description: str = "twice normal's impulse (a test's model)"
    uses_friction: bool = False

    def _scale(self, s: Strike) -> Strike:
        return Strike(self.name, 2 * s.omega, tuple(2 * x for x in s.impulse),
                      tuple(2 * x for x in s.impulse_n), 2 * s.v_G)

    def strike(self, theta, p, speed, fall=None, D=None):
        return self._scale(CYLINDER_MODELS.get("normal").strike(theta, p, speed, fall, D))

    def strike_with(self, theta, p, v1, v2, fall, elevation=(0.0, 0.0), stagger=0.0):
        return self._scale(CYLINDER_MODELS.get("normal").strike_with(theta, p, v1, v2, fall,
                                                                     elevation, stagger))

    def omega_per_impulse(self, theta, p, D=None):
        return CYLINDER_MODELS.get("normal").omega_per_impulse(theta, p, D)

    def omega_from_impulse(self, theta, p, impulse):
        return self.omega_per_impulse(theta, p) * impulse

    def turn(self, theta, p):
        return CYLINDER_MODELS.get("normal").turn(theta, p)


def run(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_a_ball_model_registered_here_is_in_table_fit_plots_and_gone_after(tmp_path):
    with BALL_MODELS.registered(FRICTIONLESS):
        got = run("table", "--D", "4,6", "--alpha", "0", "--model", "frictionless",
                  "--format", "json")
        assert got.exit_code == 0, got.output
        ref = run("table", "--D", "4,6", "--alpha", "0", "--model", "coulomb", "--set",
                  "contact.mu=0", "--format", "json")
        q_got = [r["q1d_deg"] for r in json.loads(got.stdout)["rows"]]
        q_ref = [r["q1d_deg"] for r in json.loads(ref.stdout)["rows"]]
        assert q_got == pytest.approx(q_ref, abs=1e-9)
        assert "frictionless" in run("models").stdout
        from catchplan import params

        assert run("plot", "alpha-q1", "--D", "4", "--model", "paper,frictionless", "-o",
                   str(tmp_path / "f.png")).exit_code == 0

        from catchplan.ball import curves

        fig = plots.fig_alpha_q1(curves.alpha_curves(params.load(), [0.04]))
        assert "model frictionless" in [ax.get_title() for ax in fig.axes]
    after = run("table", "--D", "4", "--model", "frictionless")
    assert after.exit_code == 2 and "frictionless" in after.stderr


def test_q1d_D_tells_every_model_apart_a_registered_one_included():
    """A line style per model (each legend entry its own), a colour per alpha_d, and each
    line the model's q1d; with the six models and more than the four styles of old."""
    from catchplan import ball, params

    p = params.load()
    Ds = np.array([0.03, 0.05])
    with BALL_MODELS.registered(FRICTIONLESS):
        models = BALL_MODELS.names()
        from catchplan.ball import curves

        fig = plots.fig_q1d_D(curves.q1d_curves(p, [0.0, math.radians(20)], Ds))
        by_model, by_alpha = fig.legends
        assert [t.get_text() for t in by_model.get_texts()] == models
        assert [t.get_text() for t in by_alpha.get_texts()] == ["0°", "20°"]
        # matplotlib names every custom dash "--"; the dash pattern itself tells them apart
        def style(line):
            return line.get_linestyle(), str(line._unscaled_dash_pattern)
        styles = [style(h) for h in by_model.legend_handles]
        assert len(set(styles)) == len(models) >= 6
        lines = fig.axes[0].get_lines()
        assert len(lines) == 2 * len(models)
        for i, m in enumerate(models):
            for j, a in enumerate([0.0, math.radians(20)]):
                line = lines[2 * i + j]
                assert style(line) == styles[i]
                want = np.degrees(ball.q1d_many(np.full(2, a), Ds, p, m))
                np.testing.assert_array_equal(line.get_ydata(), want)


def test_a_cylinder_model_registered_here_is_in_the_table_and_every_prediction():
    from catchplan import params
    from catchplan.validation.targets.cylinder_control import predict

    with CYLINDER_MODELS.registered(Doubled()):
        doc = json.loads(run("table", "--target", "cylinder", "--theta", "30", "--format",
                             "json").stdout)
        row = doc["rows"][0]
        assert row["omega_doubled_rad_s"] == pytest.approx(2 * row["omega_normal_rad_s"])
        p = params.load()
        omega, _ = predict(math.radians(30), p, np.array([0.0, 2.0, -0.5]),
                           np.array([0.0, -2.1, -0.4]), 4.4)
        assert omega["doubled"] == pytest.approx(2 * omega["normal"])
        from catchplan.cylinder import curves

        fig = plots.fig_omega_theta(curves.omega_per_impulse(p, np.radians([10.0, 30.0]),
                                                             mus=(0.5,)))
        labels = [ln.get_label() for ln in fig.axes[0].get_lines()]
        assert "doubled" in labels
    assert "doubled" not in CYLINDER_MODELS


def test_validate_plans_with_a_registered_model_and_records_its_prediction():
    with BALL_MODELS.registered(FRICTIONLESS):
        assert "frictionless" in run("validate", "--help").stdout
        r = run("validate", "--D", "6", "--model", "frictionless", "--vision", "ideal",
                "--format", "json")
        assert r.exit_code == 0, r.output
        rec = json.loads(r.stdout)["records"][0]
        assert set(rec["alpha_at_contact_deg"]) == set(BALL_MODELS.names())
        assert "frictionless" in rec["alpha_at_contact_deg"]
        assert json.loads(r.stdout)["model"] == "frictionless"
    # a name no target has is refused by click before anything runs
    r = run("validate", "--model", "frictionless", "--vision", "ideal")
    assert r.exit_code == 2 and "frictionless" in r.stderr


def test_every_target_has_its_models_and_a_table():
    assert TARGETS.names() == ["ball", "cylinder"]
    for t in TARGETS:
        assert t.default_model in t.models
        assert t.axis.key.endswith("_" + t.axis.unit)


def test_registry_refuses_a_second_entry_and_names_what_it_has():
    r: Registry = Registry("thing")
    r.register(FRICTIONLESS)
    with pytest.raises(ValueError):
        r.register(FRICTIONLESS)
    with pytest.raises(UnknownName, match="available: frictionless"):
        r.get("other")


def test_a_target_registered_here_is_offered_and_tabulated():
    """A third target (here the ball's physics under another name) needs its own modules
    and one registration: ``--target`` offers it, ``table`` tabulates it, ``models`` lists it."""
    import dataclasses

    ball = TARGETS.get("ball")
    twin = dataclasses.replace(ball, name="ball-twin", description="the ball, registered twice")
    with TARGETS.registered(twin):
        r = run("table", "--target", "ball-twin", "--D", "4", "--alpha", "0", "--format", "json")
        assert r.exit_code == 0, r.output
        ref = run("table", "--D", "4", "--alpha", "0", "--format", "json")
        assert json.loads(r.stdout)["rows"] == json.loads(ref.stdout)["rows"]
        assert json.loads(r.stdout)["target"] == "ball-twin"
        assert "ball-twin" in run("models").stdout
    assert run("table", "--target", "ball-twin").exit_code == 2
