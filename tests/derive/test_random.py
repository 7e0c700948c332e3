"""Every derivation draws sympy's random numbers from one seed (catchplan.derive._random)."""

from sympy.core import random as sr

from catchplan.derive._random import seeded


@seeded
def _draws():
    return [sr.randint(0, 10**9) for _ in range(3)], sr._assumptions_rng.random()


def test_a_seeded_derivation_draws_the_same_numbers_whatever_came_before():
    sr.seed(1)
    first = _draws()
    sr.seed(2)
    [sr.randint(0, 10) for _ in range(5)]
    assert _draws() == first
    # the control: unseeded, the generator's draws differ from one call to the next
    assert [sr.randint(0, 10**9) for _ in range(3)] != [sr.randint(0, 10**9) for _ in range(3)]


def test_the_callers_draws_are_not_disturbed():
    sr.seed(7)
    expected = [sr.randint(0, 10**9) for _ in range(3)]
    sr.seed(7)
    _draws()
    assert [sr.randint(0, 10**9) for _ in range(3)] == expected
