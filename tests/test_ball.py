"""The numeric ball model and its inverse (eq 12, 13)."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from catchplan import ball


@pytest.mark.parametrize("D,expected", [(0.04, -37.4), (0.06, -54.7)])
def test_regression_guard_the_fitted_preset_gives_the_papers_two_q1d(paper_p, D, expected):
    """A regression guard, not a validation: ``finger.base`` and ``contact.e`` were fitted
    to these two values (``catchplan fit``) under the paper's model and point finger, so
    this fails only if the model or the preset changes. The README's command for them is
    ``table --D 4,6 --alpha 0 --model paper --set finger.tip_radius=0``
    (tests/cli/test_cli.py)."""
    inv = ball.q1d(0.0, D, paper_p, "paper")
    assert inv.reachable
    assert math.degrees(inv.q1d) == pytest.approx(expected, abs=0.3)


def test_coulomb_sends_the_papers_q1d_upward(paper_p):
    """The paper's q1d sent the ball +16 to +20 deg under physics (its point finger)."""
    for D in (0.02, 0.04, 0.06, 0.08):
        q = ball.q1d(0.0, D, paper_p, "paper").q1d
        a = math.degrees(float(ball.alpha(q, D, paper_p, "coulomb")))
        assert 12.0 < a < 24.0, (D, a)


def test_alpha_wraps_into_half_open_interval():
    a = ball.wrap(np.array([math.pi, -math.pi, 3 * math.pi, 0.1, -0.1 - 2 * math.pi]))
    assert np.allclose(a, [math.pi, math.pi, math.pi, 0.1, -0.1])


def test_contact_geometry(p):
    k = ball.knock(math.radians(-50), 0.06, p, "coulomb")
    # the ball centre sits R + r from the tip point, above it, at X = -D
    dist = math.hypot(-0.06 - float(k.tip_x), float(k.ball_y) - float(k.tip_y))
    assert dist == pytest.approx(p.ball.radius + p.finger.tip_radius)
    assert float(k.ball_y) > float(k.tip_y)
    # theta is the angle of the normal from +Y, clockwise positive (eq 10)
    assert math.sin(float(k.theta)) * (p.ball.radius + p.finger.tip_radius) == pytest.approx(
        -0.06 - float(k.tip_x))


def test_no_contact_out_of_reach(p):
    k = ball.knock(np.radians([-89, 0, 89]), 0.5, p)
    assert not k.valid.any()
    assert np.isnan(k.alpha).all()


def test_ball_resting_on_a_link_is_not_a_tip_contact(p):
    """With the ball left of a hooked tip it would sit on the tip link, not the tip."""
    k = ball.knock(math.radians(-7), 0.04, p)
    r = p.ball.radius + p.finger.tip_radius
    assert abs(-0.04 - float(k.tip_x)) < r and float(k.approach_speed) > 0
    assert not bool(k.valid)


def test_unreachable_D_names_the_range(p):
    with pytest.raises(ball.Unreachable, match=r"reachable D: 0\.0 to 1\d\.\d cm"):
        ball.require_D(0.5, p)


def test_unreachable_alpha_gives_no_roots_and_the_range(p):
    inv = ball.q1d(math.radians(-80), 0.04, p)
    assert not inv.reachable and math.isnan(inv.q1d)
    lo, hi = inv.alpha_ranges[0]
    assert lo > math.radians(-80)


def test_alpha_is_monotone_on_the_papers_branch(p):
    for D in (0.02, 0.04, 0.06, 0.08):
        brs = ball.branches(D, p, "coulomb")
        assert len(brs) == 1
        assert np.all(np.diff(brs[0].alpha) > 0)


def test_several_roots_are_all_returned_lowest_reported(paper_p):
    # with the joint range opened to +-3.1 rad there are two branches at D = 6.5 cm whose
    # alpha ranges overlap near 145 deg (the point finger)
    q = paper_p.replace({"finger.q1_min": -3.1, "finger.q1_max": 3.1})
    assert len(ball.branches(0.065, q, "paper")) == 2
    a = math.radians(145.0)
    inv = ball.q1d(a, 0.065, q, "paper")
    assert len(inv.roots) == 2
    assert inv.q1d == min(inv.roots)
    for r in inv.roots:
        assert float(ball.wrap(ball.alpha(r, 0.065, q, "paper") - a)) == pytest.approx(0, abs=1e-9)


def test_tip_radius_shifts_q1d(paper_p):
    """A 5 mm tip moved the point-contact q1d by 3.5 to 6.6 deg."""
    q = paper_p.replace({"finger.tip_radius": 0.005})
    shifts = [abs(math.degrees(ball.q1d(0.0, D, q, "paper").q1d
                               - ball.q1d(0.0, D, paper_p, "paper").q1d))
              for D in (0.02, 0.04, 0.06, 0.08)]
    assert all(2.0 < s < 8.0 for s in shifts), shifts


def test_effective_mass_tends_to_the_rigid_limit(p):
    q1 = math.radians(-55)
    rigid = float(ball.alpha(q1, 0.06, p, "coulomb"))
    heavy = float(ball.alpha(q1, 0.06, p.replace({"finger.effective_mass": 1e6}), "coulomb"))
    light = float(ball.alpha(q1, 0.06, p.replace({"finger.effective_mass": 0.035}), "coulomb"))
    assert heavy == pytest.approx(rigid, abs=1e-6)
    assert abs(light - rigid) > math.radians(5)


def test_finite_mass_ball_speed_is_lower(p):
    q1 = math.radians(-55)
    rigid = float(ball.knock(q1, 0.06, p, "paper").impulse_n)
    soft = float(ball.knock(q1, 0.06, p.replace({"finger.effective_mass": 0.35}), "paper").impulse_n)
    assert soft == pytest.approx(rigid / (1 + 0.035 / 0.35))


@settings(max_examples=150, deadline=None)
@given(D=st.floats(0.0, 0.12), u=st.floats(0.0, 1.0), model=st.sampled_from(["paper", "coulomb"]))
def test_f_of_f_inverse_is_identity(p, D, u, model):
    """Every reachable alpha_d, drawn as f(q) over a branch, comes back to 1e-9 rad.

    The branch's first and last 1e-6 rad are left out: at grazing contact alpha has a
    square-root singularity in q1, and a root exact to the last bit of q1 still misses
    alpha by ~1e-8 rad there (conditioning, not solver error).
    """
    brs = ball.branches(D, p, model)
    assume(brs)  # a D with no reachable branch has nothing to invert
    br = brs[0]
    q = br.q1[0] + 1e-6 + u * (br.q1[-1] - br.q1[0] - 2e-6)
    a = float(ball.alpha(q, D, p, model))
    inv = ball.q1d(a, D, p, model)
    assert inv.reachable
    assert any(abs(r - q) < 1e-7 for r in inv.roots)
    for r in inv.roots:
        assert p.finger.q1_min <= r <= p.finger.q1_max
        err = float(ball.wrap(ball.alpha(r, D, p, model) - a))
        assert abs(err) < 1e-9


def test_vectorized_inverse_matches_brentq_on_the_scalar_code(p):
    from scipy.optimize import brentq

    from catchplan.ball import scalar as ball_scalar

    rng = np.random.default_rng(3)
    D = rng.uniform(0.02, 0.08, 50)
    a = rng.uniform(0.2, 0.5, 50)
    q = ball.q1d_many(a, D, p, "coulomb")
    args = tuple(ball.model_args(p)[k] for k in ball.GENERATED_ARGS[2:])
    for Di, ai, qi in zip(D, a, q):
        inv = ball.q1d(ai, Di, p, "coulomb")
        lo, hi = ball.brackets(ai, Di, p, "coulomb")[0]
        ref = brentq(lambda x: ball_scalar.alpha(x, Di, *args) - ai, lo, hi, xtol=1e-14)
        assert qi == pytest.approx(ref, abs=1e-10)
        assert inv.q1d == pytest.approx(ref, abs=1e-10)


def test_the_inverse_solver_finds_scipys_roots_to_the_bit(p):
    """scipy's elementwise Chandrupatla (``find_root``), given the same brackets and
    tolerances, returns the same roots as ours on every bracket of a wide table
    (docs/design.md, "Numerics": ours stays because it is faster at these sizes)."""
    from scipy.optimize import elementwise
    from catchplan.ball import BALL_MODELS, OUTPUTS, inverse, model_args, wrap

    q = p.replace({"finger.tip_radius": 0.005})
    for model in ("coulomb", "paper"):
        A, D, lo, hi = [], [], [], []
        for d in np.linspace(0.01, 0.09, 17):
            brs = inverse.branches(float(d), q, model)
            for a in np.radians(np.linspace(-30, 30, 13)):
                for b in inverse.brackets(float(a), float(d), q, model, brs)[:1]:
                    if b[0] < b[1]:
                        A.append(a), D.append(d), lo.append(b[0]), hi.append(b[1])
        A, D, lo, hi = map(np.array, (A, D, lo, hi))
        assert A.size > 100
        ours = inverse.solve(A, D, lo, hi, q, model)
        fn = BALL_MODELS.get(model).knock
        args = [np.asarray(v, float) for v in model_args(q).values()]
        i = OUTPUTS.index("alpha")

        def f(x, a, d):
            with np.errstate(invalid="ignore", divide="ignore"):
                return wrap(fn(x, d, *args)[i] - a)

        theirs = elementwise.find_root(
            f, (lo, hi), args=(A, D), maxiter=100,
            tolerances=dict(xatol=1e-14, xrtol=4 * np.finfo(float).eps, fatol=1e-13, frtol=0.0))
        assert np.all(theirs.success)
        assert np.array_equal(ours, theirs.x)


@pytest.mark.parametrize("model", ["coulomb", "routh", "compliant"])
def test_a_brackets_known_ends_are_not_evaluated_again(p, model):
    """The branch's U_alpha at a bracket's ends (the model's own values) stands in for
    evaluating them: the same roots to the bit, two calls of the model fewer; a grid
    point that is a root itself is still solved around."""
    from catchplan.ball import BALL_MODELS, inverse

    inner = BALL_MODELS.get(model)
    calls = []

    class Counting:  # the model, counting its calls
        name, description, has_stick = "counted", "a model that counts its calls", True

        def knock(self, *args):
            calls.append(1)
            return inner.knock(*args)

        def sensitivity(self, *args):
            return None

        @property
        def contact_fn(self):  # validity from the contact alone, as the model has it
            return getattr(inner, "contact_fn", None)
    counting = Counting()
    D, A = [], []
    for d in (0.03, 0.05, 0.07):
        for a in np.radians([-20.0, 0.0, 15.0]):
            D.append(d), A.append(a)
    with BALL_MODELS.registered(counting):
        lo, hi, a_lo, a_hi = [], [], [], []
        for d, a in zip(D, A):
            (b, ends), *_ = inverse._brackets(a, inverse.branches(d, p, "counted")).items()
            lo.append(b[0]), hi.append(b[1]), a_lo.append(ends[0]), a_hi.append(ends[1])
        assert np.all(np.isfinite(a_lo + a_hi))
        calls.clear()
        fresh = inverse.solve(A, D, lo, hi, p, "counted")
        n_fresh = len(calls)
        calls.clear()
        known = inverse.solve(A, D, lo, hi, p, "counted", alpha_lo=a_lo, alpha_hi=a_hi)
        assert known.tobytes() == fresh.tobytes()
        assert len(calls) == n_fresh - 2
        # an exact root on the grid: its ends are unknown (NaN) and it is solved around
        exact = inverse.solve([A[0]], [D[0]], [lo[0]], [lo[0]], p, "counted",
                              alpha_lo=[np.nan], alpha_hi=[np.nan])
        assert exact[0] == lo[0]


@pytest.mark.parametrize("model", ["coulomb", "routh", "compliant"])
def test_every_cell_solved_together_is_each_cell_solved_alone(p, model):
    """q1d_cells (every bracket of every cell in one solve: the table's path) gives each
    (alpha_d, D) the Inverse that q1d finds for it alone, to the bit, unreachable cells and
    a D the finger does not reach included."""
    import dataclasses

    from catchplan.ball import inverse

    q = p.replace({"finger.tip_radius": 0.0052})  # parameters no other test has cached
    cells = [(math.radians(a), d) for d in (0.02, 0.045, 0.07, 0.2)
             for a in (-80.0, -20.0, 0.0, 15.0, 60.0)]
    together = inverse.q1d_cells(cells, q, model)
    inverse._BRANCHES.clear()
    inverse._RUNS.clear()
    alone = [inverse.q1d(a, d, q, model) for a, d in cells]
    assert [dataclasses.astuple(x) for x in together] == [dataclasses.astuple(x) for x in alone]
    assert any(x.reachable for x in alone) and any(not x.reachable for x in alone)


def test_the_branch_cache_holds_the_model_it_was_found_for(p):
    """A name registered anew is another model: the cache's key holds the model object
    itself (its id alone could be a later model's once the first is gone: a test saw
    another model's branches that way)."""
    import gc
    import weakref

    from catchplan.ball import BALL_MODELS, GeneratedBallModel, inverse
    from catchplan._generated import ball as gball

    model = GeneratedBallModel("held", "a test's model", gball.knock_paper)
    ref = weakref.ref(model)
    with BALL_MODELS.registered(model):
        inverse.branches(0.05, p, "held")
    del model
    gc.collect()
    assert ref() is not None  # alive while its branches are remembered
    assert any(k[2] == "held" and k[4] == inverse._Same(ref()) for k in inverse._BRANCHES)
    assert inverse._Same(ref()) != inverse._Same(BALL_MODELS.get("paper"))


def test_models_of_one_contact_share_the_validity_grid_to_the_bit(p, monkeypatch):
    """Every registered model has one contact function (knock_contact): after one of them
    found the runs of valid contact, the others take them without a validity call, and
    their branches are those each finds on its own (cache emptied). A model without a
    contact function (a test's) finds its own."""
    from catchplan.ball import inverse

    Ds = [0.02, 0.05, 0.08]
    q = p.replace({"finger.tip_radius": 0.0051})  # parameters no other test has cached

    def branches(model):
        inverse._BRANCHES.clear()
        return [[(b.q1.tobytes(), b.alpha.tobytes(), b.model_alpha.tobytes()) for b in brs]
                for brs in inverse.branches_many(Ds, q, model)]
    alone = {}
    for m in ("paper", "routh", "compliant", "coulomb"):
        inverse._RUNS.clear()
        alone[m] = branches(m)
    calls = []
    real = inverse.valid
    monkeypatch.setattr(inverse, "valid", lambda *a, **k: calls.append(1) or real(*a, **k))
    inverse._RUNS.clear()
    assert branches("paper") == alone["paper"] and calls
    for m in ("routh", "compliant", "coulomb"):
        calls.clear()
        assert branches(m) == alone[m] and not calls
    from catchplan.ball import BALL_MODELS, GeneratedBallModel
    from catchplan._generated import ball as gball

    own = GeneratedBallModel("own", "a test's model", gball.knock_paper)
    with BALL_MODELS.registered(own):
        calls.clear()
        assert branches("own") == alone["paper"] and calls


@pytest.mark.parametrize("model", ["paper", "routh", "compliant"])
def test_branches_found_together_are_each_Ds_branches_found_alone(p, model):
    """``branches_many`` (one validity grid over (q1, D), every edge bisected at once, one
    impact call along every run) gives each D the branches it gets alone, to the bit --
    including D with no branch and D with two."""
    from catchplan.ball import inverse

    q = p.replace({"finger.q1_min": -3.1, "finger.q1_max": 3.1})  # two branches at 6.5 cm
    Ds = [0.0, 0.02, 0.045, 0.065, 0.08, 0.2]
    inverse._BRANCHES.clear()
    alone = [inverse.branches(D, q, model) for D in Ds]
    inverse._BRANCHES.clear()
    together = inverse.branches_many(Ds[::-1], q, model)[::-1]
    assert [len(b) for b in alone] == [len(b) for b in together]
    assert len(alone[-1]) == 0 and max(len(b) for b in alone) >= 2
    for a, t in zip(alone, together):
        for x, y in zip(a, t):
            assert x.q1.tobytes() == y.q1.tobytes() and x.alpha.tobytes() == y.alpha.tobytes()


def test_tip_and_jacobian_together_are_the_two_apart_to_the_bit():
    """kinematics.tip_and_jacobian (what the compliant knock steps with) against tip and
    tip_jacobian, on arrays and scalars, and the Jacobian against finite differences."""
    from catchplan import kinematics

    rng = np.random.default_rng(8)
    q1, q2 = rng.uniform(-2, 2, 500), rng.uniform(0, 3, 500)
    l1, l2, root = 0.067, 0.03, (-0.049, 0.0)
    (px, py), J = kinematics.tip_and_jacobian(q1, q2, l1, l2, root=root)
    tx, ty = kinematics.tip(q1, q2, l1, l2, root=root)
    assert px.tobytes() == tx.tobytes() and py.tobytes() == ty.tobytes()
    for got, want in zip(J, kinematics.tip_jacobian(q1, q2, l1, l2)):
        assert all(g.tobytes() == w.tobytes() for g, w in zip(got, want))
    h = 1e-7
    for j, dq in enumerate(((h, 0.0), (0.0, h))):
        hi = kinematics.tip(q1 + dq[0], q2 + dq[1], l1, l2)
        lo = kinematics.tip(q1 - dq[0], q2 - dq[1], l1, l2)
        for r in range(2):
            assert np.max(np.abs((hi[r] - lo[r]) / (2 * h) - J[r][j])) < 1e-7
    assert kinematics.tip_and_jacobian(0.3, 1.2, l1, l2)[0] == kinematics.tip(0.3, 1.2, l1, l2)
