"""A scalar, hand-written ``math`` implementation of U_alpha = f(q1, D) (eq 12).

Written directly from the paper's equations and the ``coulomb`` premises, independently of
the sympy derivation, for two uses: the tests compare it with the generated code (two
routes to one number), and ``benchmarks/bench_inverse.py`` uses it as the per-point
baseline of the vectorized inverse. It does not check validity (use :mod:`catchplan.ball`).
"""

from __future__ import annotations

import math


def alpha(q1: float, D: float, l1: float, l2: float, base: float, tip_radius: float,
          R: float, V: float, speed: float, e: float, mu: float, M: float, k: float,
          inv_m: float, model: str = "coulomb") -> float:
    """U_alpha [rad, unwrapped] of the knock; arguments as :func:`catchplan.ball.model_args`."""
    s, c = math.sin(q1), math.cos(q1)
    # eq 11 with q2 = 90 deg, root joint at X = -base
    px = -base + l1 * s + l2 * c  # the tip's height drops out: only dx fixes theta
    vx = speed * (l1 * c - l2 * s)
    vy = -speed * (l1 * s + l2 * c)
    # ball centre at X = -D, R + r above the tip point; eq 10
    rr = R + tip_radius
    dx = -D - px
    dy = math.sqrt(rr * rr - dx * dx)
    th = math.atan2(dx, dy)
    st, ct = math.sin(th), math.cos(th)
    # Sigma_C: x_C = (cos th, -sin th), y_C = n = (sin th, cos th)
    v_t = vx * ct - vy * st
    v_n = vx * st + vy * ct
    u_t = V * st  # ball falls at (0, -V)
    u_n = -V * ct
    red = 1.0 / (1.0 / M + inv_m)  # reduced mass of the normal impact
    jn = (1.0 + e) * (v_n - u_n) * red
    un_out = u_n + jn / M
    if model == "paper":
        ut_out = u_t + mu * jn / M
    elif model == "coulomb":
        v_ct = v_t + speed * tip_radius  # the finger's material contact point
        slip = u_t - v_ct
        k_t = 1.0 / M + 1.0 / (k * M) + inv_m  # tangential compliance incl. the spin
        jt_stick = -slip / k_t
        if abs(jt_stick) <= mu * jn:
            jt = jt_stick
        else:
            jt = -math.copysign(mu * jn, slip)
        ut_out = u_t + jt / M
    else:
        raise ValueError(f"unknown model {model!r}")
    return -th + math.atan2(un_out, ut_out)  # eq 8, 9
