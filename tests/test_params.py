import math

import pytest

from catchplan import params as P


def test_preset_loads_with_sources(p):
    assert p.ball.radius == 0.035 and p.ball.mass == 0.035
    assert p.sources["ball.radius"].kind == "paper"
    assert p.sources["finger.base"].kind == "fitted"
    assert p.sources["finger.l1"].kind == "assumed"
    assert math.isinf(p.finger.effective_mass)
    assert p.finger.speed == pytest.approx(math.pi / 0.1)
    assert set(p.as_dict()) == set(P.SPECS)


def test_hollow_ball_inertia_ratio_is_derived(p):
    assert p.sources["ball.inertia_ratio"].kind == "derived"
    assert p.ball.inertia_ratio == pytest.approx(P.shell_inertia_ratio(0.035, 0.035, 1100.0))
    assert 0.62 < p.ball.inertia_ratio < 0.64  # the issue: "about 0.63"


def test_shell_inertia_ratio_limits():
    R = 0.035
    solid_mass = 1100.0 * 4 / 3 * math.pi * R**3
    assert P.shell_inertia_ratio(solid_mass, R, 1100.0) == pytest.approx(0.4)
    assert P.shell_inertia_ratio(solid_mass * 1e-4, R, 1100.0) == pytest.approx(2 / 3, rel=1e-3)
    with pytest.raises(P.ParamError):
        P.shell_inertia_ratio(2 * solid_mass, R, 1100.0)


def test_cylinder_mass_from_density(p):
    assert p.cylinder.mass == pytest.approx(30.0 * math.pi * 0.025**2 * 0.2)
    assert p.cylinder.inertia == pytest.approx(p.cylinder.mass * (3 * 0.025**2 + 0.2**2) / 12)


def test_overrides_are_checked_and_sourced(p):
    q = p.replace({"contact.mu": 0.5})
    assert q.contact.mu == 0.5 and q.sources["contact.mu"].kind == "set"
    assert p.contact.mu == 0.2  # frozen original untouched


@pytest.mark.parametrize("key,value,fragment", [
    ("contact.e", 1.5, "valid range [0, 1]"),
    ("contact.e", -0.1, "valid range [0, 1]"),
    ("ball.radius", -0.01, "valid range (0, 0.5]"),
    ("ball.mass", 0.0, "valid range (0, 10]"),
    ("ball.mass", "abc", "is not a number"),
    ("finger.l1", float("nan"), "NaN"),
    ("finger.l1", float("inf"), "not finite"),
])
def test_bad_values_name_key_and_range(p, key, value, fragment):
    with pytest.raises(P.ParamError) as exc:
        p.replace({key: value})
    msg = str(exc.value)
    assert key in msg and fragment in msg and "\n" not in msg


def test_unknown_key_lists_valid_keys(p):
    with pytest.raises(P.ParamError, match="unknown parameter key 'ball.colour'"):
        p.replace({"ball.colour": 1})


def test_parse_assignment():
    assert P.parse_assignment("finger.l1=0.07") == ("finger.l1", 0.07)
    assert P.parse_assignment("finger.effective_mass=inf")[1] == math.inf
    with pytest.raises(P.ParamError, match="not KEY=VALUE"):
        P.parse_assignment("finger.l1")


def test_toml_round_trip(p, tmp_path):
    q = p.replace({"contact.mu": 0.35, "finger.tip_radius": 0.005})
    path = tmp_path / "c.toml"
    path.write_text(P.to_toml(q))
    r = P.load(config=path)
    assert r.as_dict() == q.as_dict()
    assert r.sources["contact.mu"].kind == "set"


def test_config_errors(tmp_path):
    with pytest.raises(P.ParamError, match="does not exist"):
        P.load(config=tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[ball\nradius=1")
    with pytest.raises(P.ParamError, match="not valid TOML"):
        P.load(config=bad)
    sec = tmp_path / "sec.toml"
    sec.write_text("[balls]\nradius = 1\n")
    with pytest.raises(P.ParamError, match="unknown section"):
        P.load(config=sec)
    with pytest.raises(P.ParamError, match="unknown preset"):
        P.load("nosuch")


def test_joint_range_must_be_ordered(p):
    with pytest.raises(P.ParamError, match="q1_min"):
        p.replace({"finger.q1_min": 1.0, "finger.q1_max": 0.5})


def test_a_folded_key_is_read_as_the_keys_it_folded_into():
    """``mujoco.contact_ms`` is now each pair's own contact time: a record that holds it at
    the value the contact times give loads as they say, one that holds another is refused
    in one line, and set-ups compare without it."""
    from catchplan.finger import as_simulated

    p = P.load(overrides={"mujoco.contact_ms": 1.0})
    assert p.as_dict() == P.load().as_dict()
    short = P.load(overrides={"mujoco.contact_ms": 0.25, "contact.duration": 0.00025})
    assert short.contact.duration == 0.00025 and "mujoco.contact_ms" not in short.as_dict()
    with pytest.raises(P.ParamError, match="mujoco.contact_ms is now contact.duration"):
        P.load(overrides={"mujoco.contact_ms": 0.25})
    flat = {**P.load().as_dict(), "mujoco.contact_ms": 1.0}
    assert as_simulated(flat) == as_simulated(P.load().as_dict())


def test_an_older_friction_time_is_read_as_the_ratio_it_was():
    """``mujoco.friction_ms`` (one friction time constant for every pair) is now
    ``mujoco.friction_ratio`` x each pair's contact time: a record that holds 0 was written
    with friction on the contact's reference and reads as ratio 0; one that holds the
    contact time reads as ratio 1; one that no ratio gives (another time, or pairs of
    different contact times) is refused in one line."""
    assert P.load().group("mujoco").friction_ratio == 1.0
    assert P.load(overrides={"mujoco.friction_ms": 0.0}).group("mujoco").friction_ratio == 0.0
    assert P.load(overrides={"mujoco.friction_ms": 1.0}).as_dict() == P.load().as_dict()
    short = {"contact.duration": 0.00025, "cylinder.duration": 0.00025}
    assert P.load(overrides={"mujoco.friction_ms": 0.25, **short}).as_dict() == \
        P.load(overrides=short).as_dict()
    with pytest.raises(P.ParamError, match="mujoco.friction_ms is now mujoco.friction_ratio"):
        P.load(overrides={"mujoco.friction_ms": 0.5})
    with pytest.raises(P.ParamError, match="no one value"):
        P.load(overrides={"mujoco.friction_ms": 1.0, "cylinder.duration": 0.0005})


def test_a_record_is_read_as_it_was_run():
    """``as_recorded``: a key a record predates is the preset's value unless its spec says
    what such records were made with (``mujoco.friction_ratio``: 0); a folded key the record
    holds says it instead; a key the record gives stays."""
    import catchplan.validation  # noqa: F401  (registers the mujoco.* settings)

    assert P.as_recorded({})["mujoco.friction_ratio"] == 0.0
    assert P.as_recorded({"mujoco.friction_ms": 0.0})["mujoco.friction_ratio"] == 0.0
    assert "mujoco.friction_ratio" not in P.as_recorded({"mujoco.friction_ms": 1.0})
    assert P.as_recorded({"mujoco.friction_ratio": 1.0})["mujoco.friction_ratio"] == 1.0
    assert "contact.mu" not in P.as_recorded({})  # no legacy: the preset's value
