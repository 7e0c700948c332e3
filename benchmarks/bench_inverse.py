"""The vectorized inverse q1d = f^-1(alpha_d) against a per-point brentq loop.

Both solve the same 1e5 (D, alpha_d) points inside the same brackets (the bracket search is
done once, beforehand, and timed by neither). The baseline calls scipy.optimize.brentq on
the hand-written scalar ``math`` implementation of f (catchplan.ball.scalar); the
contender is catchplan.ball.solve on the generated numpy code. Aim: >= 200x.
Usage: python benchmarks/bench_inverse.py [N] [MODEL]
"""

import inspect
import math
import sys
import time

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan import ball, params
from catchplan.ball import scalar as ball_scalar

import numpy as np  # noqa: E402  (after catchplan)
from scipy.optimize import brentq  # noqa: E402


def main(n: int = 100_000, model: str = "coulomb") -> tuple[float, float]:
    p = params.load()
    rng = np.random.default_rng(0)
    Ds = np.round(rng.uniform(0.02, 0.08, 200), 4)  # 200 distinct D, brackets searched once each
    D = rng.choice(Ds, n)
    a = rng.uniform(math.radians(0), math.radians(20), n)
    t0 = time.perf_counter()
    brs = {d: ball.branches(float(d), p, model) for d in Ds}
    lo = np.empty(n)
    hi = np.empty(n)
    for i in range(n):
        (lo[i], hi[i]), *_ = ball.brackets(float(a[i]), float(D[i]), p, model, brs[D[i]])
    t_br = time.perf_counter() - t0

    t0 = time.perf_counter()
    q_vec = ball.solve(a, D, lo, hi, p, model)
    t_vec = time.perf_counter() - t0

    # the scalar f takes the impact's arguments only (model_args has the hand's too)
    names = list(inspect.signature(ball_scalar.alpha).parameters)[2:-1]
    margs = ball.model_args(p)
    args = tuple(margs[k] for k in names)
    m = min(n, 5000)  # the loop is timed on a subset and scaled: it is linear in n
    t0 = time.perf_counter()
    q_ref = np.array([brentq(lambda x, d=D[i], t=a[i]: ball_scalar.alpha(x, d, *args, model=model) - t,
                             lo[i], hi[i], xtol=1e-14, rtol=8.9e-16) for i in range(m)])
    t_loop = (time.perf_counter() - t0) * n / m
    err = np.max(np.abs(q_vec[:m] - q_ref))
    ratio = t_loop / t_vec
    print(f"points: {n} ({model}); bracket search (untimed in both): {t_br:.2f} s")
    print(f"brentq loop over scalar math f: {t_loop:.3f} s (timed on {m}, scaled)")
    print(f"vectorized solve:               {t_vec:.3f} s")
    print(f"speed-up: {ratio:.0f}x (aim >= 200x); max |q1 difference| {err:.1e} rad")
    return ratio, err


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100_000,
         sys.argv[2] if len(sys.argv) > 2 else "coulomb")
