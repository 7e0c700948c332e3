r"""Success rates and their confidence intervals.

:func:`wilson` is the Wilson score interval for a binomial proportion,

.. math:: \frac{\hat p + \frac{z^2}{2n} \pm z \sqrt{\frac{\hat p (1 - \hat p)}{n}
          + \frac{z^2}{4 n^2}}}{1 + \frac{z^2}{n}},

which, unlike the normal approximation, stays inside [0, 1] and is sensible at 0/n and n/n.

:func:`compare` sets a strategy's successes against a control's: both rates, their
difference and the two-sided p-value of Fisher's exact test on the 2x2 table
(``scipy.stats.fisher_exact``: the probability, under equal rates and the margins fixed, of
a table no more probable than the one seen).

:func:`sign_test` sets two predictions of the same cases against each other: how often one
is the closer, and the two-sided binomial p-value of that count under "either is as likely
to be closer" (ties left out; ``scipy.stats.binomtest``).
"""

from __future__ import annotations

import math

#: z for a two-sided 95 % interval.
Z95 = 1.959963984540054


def wilson(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval (low, high) for ``successes`` out of ``trials``; (0, 1) for none."""
    if trials < 0 or successes < 0 or successes > trials:
        raise ValueError(f"need 0 <= successes <= trials, got {successes}/{trials}")
    if trials == 0:
        return 0.0, 1.0
    n = float(trials)
    p = successes / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, centre - half), min(1.0, centre + half)


def fisher_p(k1: int, n1: int, k2: int, n2: int) -> float:
    """Two-sided p-value of Fisher's exact test that ``k1``/``n1`` and ``k2``/``n2`` come from
    one success rate (NaN where either count has no trials: nothing to tell apart)."""
    for k, n in ((k1, n1), (k2, n2)):
        if n < 0 or k < 0 or k > n:
            raise ValueError(f"need 0 <= successes <= trials, got {k}/{n}")
    if n1 == 0 or n2 == 0:
        return math.nan
    from scipy.stats import fisher_exact

    return float(fisher_exact([[k1, n1 - k1], [k2, n2 - k2]], alternative="two-sided").pvalue)


def compare(k1: int, n1: int, k2: int, n2: int) -> dict:
    """A strategy (``k1`` of ``n1``) against a control (``k2`` of ``n2``): both rates (NaN for
    no trials), the difference strategy - control and Fisher's two-sided p-value."""
    r1 = k1 / n1 if n1 else math.nan
    r2 = k2 / n2 if n2 else math.nan
    return {"rate": r1, "control_rate": r2, "difference": r1 - r2,
            "fisher_p": fisher_p(k1, n1, k2, n2)}


def sign_test(closer: int, farther: int) -> float:
    """Two-sided p of ``closer`` wins in ``closer + farther`` paired cases at even odds (1
    when there is no untied case)."""
    n = closer + farther
    if n == 0:
        return 1.0
    from scipy.stats import binomtest

    return float(binomtest(closer, n, 0.5).pvalue)
