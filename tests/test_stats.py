"""Wilson score intervals and Fisher's exact test against published and counted values."""

import math

import pytest

from catchplan.stats import compare, fisher_p, wilson


@pytest.mark.parametrize("k,n,lo,hi", [
    (0, 10, 0.0, 0.2775),
    (10, 10, 0.7225, 1.0),
    (5, 10, 0.2366, 0.7634),
    (9, 10, 0.5958, 0.9821),
    (81, 263, 0.2553, 0.3662),
])
def test_wilson_known_values(k, n, lo, hi):
    a, b = wilson(k, n)
    assert a == pytest.approx(lo, abs=1e-4) and b == pytest.approx(hi, abs=1e-4)


def test_wilson_rejects_impossible_counts():
    with pytest.raises(ValueError):
        wilson(11, 10)
    assert wilson(0, 0) == (0.0, 1.0)


@pytest.mark.parametrize("k1,n1,k2,n2,p", [
    (3, 4, 1, 4, 34 / 70),  # Fisher's lady tasting tea, 3 of 4 cups right: p = 17/35
    (10, 10, 0, 10, 2 / math.comb(20, 10)),  # only the two extreme tables are as rare
    (1, 1, 0, 1, 1.0),
    (7, 10, 7, 10, 1.0),
])
def test_fisher_two_sided_known_values(k1, n1, k2, n2, p):
    assert fisher_p(k1, n1, k2, n2) == pytest.approx(p, rel=1e-9)
    assert fisher_p(k2, n2, k1, n1) == pytest.approx(p, rel=1e-9)  # symmetric


def test_fisher_by_enumerating_the_hypergeometric_tables():
    # 9 of 10 against 4 of 12: sum the probabilities of every table (margins fixed) no more
    # probable than the one seen
    k1, n1, k2, n2 = 9, 10, 4, 12
    m = k1 + k2

    def prob(a):
        return math.comb(n1, a) * math.comb(n2, m - a) / math.comb(n1 + n2, m)

    seen = prob(k1)
    want = sum(prob(a) for a in range(max(0, m - n2), min(n1, m) + 1)
               if prob(a) <= seen * (1 + 1e-7))
    assert fisher_p(k1, n1, k2, n2) == pytest.approx(want, rel=1e-9)
    assert want < 0.05


def test_compare_reports_rates_and_difference():
    got = compare(9, 10, 4, 12)
    assert got["rate"] == 0.9 and got["control_rate"] == pytest.approx(1 / 3)
    assert got["difference"] == pytest.approx(0.9 - 1 / 3)
    none = compare(0, 0, 5, 10)
    assert math.isnan(none["rate"]) and math.isnan(none["fisher_p"])
    with pytest.raises(ValueError):
        fisher_p(11, 10, 0, 10)


def test_the_sign_test_is_the_binomial_tail():
    """9 of 10 untied cases closer: 2 * (C(10,9) + C(10,10)) / 2^10 = 22/1024; none: 1."""
    from catchplan.stats import sign_test

    assert sign_test(9, 1) == pytest.approx(22 / 1024, rel=1e-12)
    assert sign_test(5, 5) == pytest.approx(1.0)
    assert sign_test(0, 0) == 1.0
