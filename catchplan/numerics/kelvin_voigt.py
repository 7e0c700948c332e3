r"""The no-pull Kelvin-Voigt contact: the damping ratio that gives a restitution.

A contact that pushes as a spring and a dashpot in parallel and cannot pull ends when its
force returns to zero. Its restitution depends on the damping ratio alone, so a contact of
a given duration and restitution (``contact.duration``, ``contact.e``; ``cylinder.*``)
has one stiffness and one damping. The ball's and the cylinder's ``compliant`` models
read it here.
"""

from __future__ import annotations

import functools
import math

from .brentq import brentq


def no_pull_end(zeta: float) -> tuple[float, float]:
    r"""For :math:`\ddot x + 2\zeta\dot x + x = 0` from x = 0, :math:`\dot x = 1`: the
    time at which :math:`x + 2\zeta\dot x` (the force) returns to 0, and :math:`-\dot x`
    then (the restitution of a contact that cannot pull). Under-damped, critical
    (:math:`\tau = 2`, :math:`e = e^{-2}`) and over-damped, where with
    :math:`r_\pm = -\zeta \pm s`, :math:`s = \sqrt{\zeta^2 - 1}`, the force is 0 at
    :math:`e^{2s\tau} = (1 + 2\zeta r_-)/(1 + 2\zeta r_+)`."""
    if zeta < 1.0:
        w = math.sqrt(1.0 - zeta * zeta)
        tau = (math.pi - math.atan2(2.0 * zeta * w, 1.0 - 2.0 * zeta * zeta)) / w
        xd = math.exp(-zeta * tau) * (math.cos(w * tau) - zeta / w * math.sin(w * tau))
        return tau, -xd
    if zeta == 1.0:
        return 2.0, math.exp(-2.0)
    s = math.sqrt(zeta * zeta - 1.0)
    rp, rm = -zeta + s, -zeta - s
    tau = math.log((1.0 + 2.0 * zeta * rm) / (1.0 + 2.0 * zeta * rp)) / (2.0 * s)
    xd = (rp * math.exp(rp * tau) - rm * math.exp(rm * tau)) / (2.0 * s)
    return tau, -xd


#: The bracket of the damping ratio for e down to about 0.21 (every committed record's
#: root is Brent's in it), and its continuation through critical damping for less.
_ZETA_BRACKET, _ZETA_MAX = (1e-12, 0.7), 1e3
#: The least restitution the no-pull contact is given: it reaches 0 only with infinite
#: damping, so a smaller ``contact.e`` or ``cylinder.e`` (0 is allowed) is taken as this.
E_MIN = 0.01


@functools.lru_cache(maxsize=64)
def damping_ratio(e: float) -> tuple[float, float]:
    """The damping ratio whose no-pull contact rebounds with ``e`` (at least :data:`E_MIN`),
    and that contact's duration in units of 1/omega_n (Brent on zeta,
    :func:`catchplan.numerics.brentq.brentq`: scipy's root without importing ``scipy.optimize``)."""
    if e >= 1.0:
        return 0.0, math.pi
    e = max(e, E_MIN)
    lo, hi = _ZETA_BRACKET
    if e < no_pull_end(hi)[1]:  # more damping than the usual bracket holds
        lo, hi = hi, 2.0 * hi
        while no_pull_end(hi)[1] > e and hi < _ZETA_MAX:
            lo, hi = hi, 2.0 * hi
    z = brentq(lambda z: no_pull_end(z)[1] - e, lo, hi, xtol=1e-15)
    return z, no_pull_end(z)[0]
