r"""A planar frictional impact of two bodies at one point, solved in impulse space.

Routh's method (Stronge, *Impact Mechanics*, ch. 5): during the contact, the relative
velocity of the two contact points, :math:`c = (c_t, c_n)` in the contact frame (t along
the surface, n the normal, :math:`c_n < 0` approaching), changes with the impulse
:math:`P = (P_t, P_n)` on body 1 through the contact-space inverse inertia of both bodies,

.. math:: \mathrm dc = K\,\mathrm dP, \qquad K = W_1 + W_2 =
          \begin{pmatrix} K_{tt} & K_{tn} \\ K_{tn} & K_{nn} \end{pmatrix},

and Coulomb friction ties :math:`\mathrm dP_t` to the normal impulse :math:`p = P_n`, the
independent variable: :math:`\mathrm dP_t = -\mu\,\mathrm{sgn}(c_t)\,\mathrm dp` while
sliding. The sliding may stop; then it stays stopped if the impulse ratio sticking needs,
:math:`-K_{tn}/K_{tt}`, lies inside the cone (:math:`|K_{tn}| \le \mu K_{tt}`), or
reverses, sliding the way :math:`K_{tn}` drives it. So :math:`c(p)` is piecewise linear
with at most two pieces, and every quantity below has a closed form (all numpy, every
argument broadcast).

Compression ends at :math:`p_c`, where :math:`c_n = 0`. The impact ends at :math:`p_f`,
by one of two restitution laws:

* ``newton`` (kinematic): :math:`c_n(p_f) = -e\,c_n(0)`;
* ``stronge`` (energetic): the work of the normal force in restitution is :math:`e^2`
  times the work in compression,
  :math:`\int_{p_c}^{p_f} c_n\,\mathrm dp = -e^2 \int_0^{p_c} c_n\,\mathrm dp`.

They differ exactly where :math:`K_{tn} \ne 0` and friction acts: with :math:`K_{tn} = 0`
the normal problem does not feel the tangential one, :math:`c_n` is one line, and both
give :math:`p_f = (1 + e) p_c`. Newton's law can then put energy into the bodies; Stronge's
cannot (tests).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The restitution laws :func:`solve` knows.
LAWS = ("newton", "stronge")


@dataclass(frozen=True)
class Impact:
    r"""The impulse on body 1 and how the contact ended, as arrays broadcast over the
    inputs: ``P_t``, ``P_n`` [N s]; ``c_t``, ``c_n`` the relative velocity after [m/s];
    ``stick`` True where the contact ends sticking; NaN where the contact jams (a
    sliding piece along which the normal velocity does not grow, :math:`b \le 0`)."""

    P_t: np.ndarray
    P_n: np.ndarray
    c_t: np.ndarray
    c_n: np.ndarray
    stick: np.ndarray


def _pieces(K_tt, K_tn, K_nn, c_t0, mu):
    """The two linear pieces of c(p): the friction ratio r = dP_t/dp, the normal rate
    b = dc_n/dp of each, the normal impulse p1 where the first ends, and whether the second
    sticks."""
    s0 = np.sign(c_t0)
    r_a = -s0 * mu
    a_a = K_tt * r_a + K_tn  # dc_t/dp while sliding as at the start
    b_a = K_nn + K_tn * r_a
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # the slide stops where dc_t/dp opposes c_t: the signs, not their product, which
        # underflows to 0 for a subnormal c_t0 and would let the slide run on for ever
        p1 = np.where(c_t0 == 0.0, 0.0,
                      np.where(np.sign(a_a) * s0 < 0.0, -c_t0 / a_a, np.inf))
        sticks = np.abs(K_tn) <= mu * K_tt
        r_b = np.where(sticks, -K_tn / K_tt, -np.sign(K_tn) * mu)
    b_b = K_nn + K_tn * r_b
    return r_a, b_a, r_b, b_b, p1, sticks


def _reach(c0, b_a, b_b, p1, level):
    """The normal impulse at which c_n, rising from c0 along b_a up to p1 and along b_b
    after, reaches ``level``."""
    c1 = c0 + b_a * np.where(np.isinf(p1), 0.0, p1)
    with np.errstate(divide="ignore", invalid="ignore"):
        first = (level - c0) / b_a
        second = p1 + (level - c1) / b_b
    in_first = np.isinf(p1) | (first <= p1)
    return np.where(in_first, first, second)


def _work_to(c0, b_a, b_b, p1, p):
    r""":math:`\int_0^p c_n\,\mathrm dp'` along the two pieces."""
    x_a = np.minimum(p, p1)
    x_b = np.maximum(p - p1, 0.0)
    c1 = c0 + b_a * x_a
    return c0 * x_a + 0.5 * b_a * x_a**2 + c1 * x_b + 0.5 * b_b * x_b**2


def _stronge_end(c0, b_a, b_b, p1, p_c, e):
    """p_f > p_c with the restitution work e^2 times the compression's."""
    want = -(e**2) * _work_to(c0, b_a, b_b, p1, p_c)  # >= 0, the work to release
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        in_a = p_c < p1
        room_a = np.where(in_a, 0.5 * b_a * (np.minimum(p1, 1e300) - p_c) ** 2, 0.0)
        done_in_a = in_a & (want <= room_a)
        only_a = p_c + np.sqrt(2.0 * want / b_a)
        # the rest on the second piece, starting at c1 = c_n(p1) >= 0 (or at 0 from p_c)
        start = np.where(in_a, p1, p_c)
        c1 = np.where(in_a, b_a * (np.minimum(p1, 1e300) - p_c), 0.0)
        left = want - room_a
        x = (-c1 + np.sqrt(c1**2 + 2.0 * b_b * left)) / b_b
    return np.where(done_in_a, only_a, start + x)


def solve(K_tt, K_tn, K_nn, c_t0, c_n0, mu, e, law: str = "newton") -> Impact:
    r"""The impact of two bodies with contact-space inverse inertia ``K`` (:math:`W_1 +
    W_2`, [1/kg]) meeting at relative velocity (``c_t0``, ``c_n0 < 0``) [m/s].

    Parameters
    ----------
    K_tt, K_tn, K_nn : array_like
        Entries of the symmetric positive definite K in the contact frame.
    c_t0, c_n0 : array_like
        Relative velocity of body 1's contact point over body 2's before the impact.
    mu, e : array_like
        Coulomb friction coefficient; coefficient of restitution (``law``'s).
    law : {"newton", "stronge"}
        The restitution law (module docstring).

    Returns
    -------
    Impact
        The impulse on body 1 (body 2 gets its opposite) and the relative velocity after.
    """
    if law not in LAWS:
        raise ValueError(f"unknown restitution law {law!r}; known: {', '.join(LAWS)}")
    K_tt, K_tn, K_nn, c_t0, c_n0, mu, e = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (K_tt, K_tn, K_nn, c_t0, c_n0, mu, e)))
    r_a, b_a, r_b, b_b, p1, sticks = _pieces(K_tt, K_tn, K_nn, c_t0, mu)
    jam = ((b_a <= 0.0) & (p1 > 0.0)) | ((b_b <= 0.0) & np.isfinite(p1))
    p_c = _reach(c_n0, b_a, b_b, p1, 0.0)
    if law == "newton":
        p_f = _reach(c_n0, b_a, b_b, p1, -e * c_n0)
    else:
        p_f = _stronge_end(c_n0, b_a, b_b, p1, p_c, e)
    p_f = np.where(jam, np.nan, p_f)
    x_a = np.minimum(p_f, p1)
    x_b = np.maximum(p_f - p1, 0.0)
    P_t = r_a * x_a + r_b * x_b
    c_t = c_t0 + K_tt * P_t + K_tn * p_f
    c_n = c_n0 + K_tn * P_t + K_nn * p_f
    stick = (x_b > 0.0) & sticks
    return Impact(P_t=P_t, P_n=p_f, c_t=np.where(stick, 0.0, c_t), c_n=c_n, stick=stick)
