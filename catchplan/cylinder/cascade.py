r"""The ``cascade`` strike: the two strikes in their order, and every contact again.

``staggered`` takes the strikes as two impacts, the cylinder moving between them. After
the second impact the cylinder turns faster, and the first striker's contact, which the
first impact left separating at :math:`e` times its approach, can close again: in
pybullet, per sub-step, the first striker touches a second time 0.25-0.3 ms after the
other's impact and adds 10-15 % to omega (``experiments/cylinder_cascade.py``). Whether
and when it closes depends on the geometry: the cylinder falls at about 4.4 m/s past
tips that rise at a few cm/s, so within 0.5 ms its surface slides 2 mm along the round
tip and each contact's elevation (how far round the axis it lies) moves by degrees, and
with it the share of the fall that presses into the contact.

This module follows the strike as a sequence of impacts with free flight between them
(an event-driven rigid-body model: each impact instantaneous, one contact at a time where
the first touches are apart). Each impact is one contact's exact Coulomb impulse
(:func:`.contact.contact_solve` with that finger alone), at the contact's present
elevation. Between impacts the cylinder's velocity and spin and the tips' velocities are
constant, so in the plane across the axis at a contact the tip's centre moves on a
straight line relative to the axis:

.. math::

    q(t) = q_0 + w\,t, \qquad w = \big((v_{tip} - v_{axis})\cdot h,\;
    (v_{tip} - v_{axis})\cdot z\big),

with :math:`h` the outward horizontal toward the tip, :math:`v_{axis} = V + W \times
(s\,\hat a)` the velocity of the axis point at the contact's axial position :math:`s`.
The contact is closed where :math:`|q| = R + r` (cylinder plus tip radius); its elevation
is :math:`\operatorname{atan2}(q_z, q_h)`. The next closing of a contact is the smaller
positive root of :math:`|w|^2 t^2 + 2\,q\cdot w\,t + |q|^2 - (R + r)^2 = 0`, so the
events are found exactly, without a time step.

The tips keep their measured velocities throughout (each finger's effective mass at its
contact is 27-133 times the cylinder's at theta = 0-50 deg, and its servo drives it on),
the axis keeps its direction (the cylinder turns about 1 degree in the millisecond), and
gravity is left out (its 0.01 m/s in a millisecond against approaches of 0.2-1 m/s). The
second striker's first touch is the one measured (``stagger``); contacts closing later
than ``window`` after it are not counted, since a catch reads omega then. At
``stagger`` 0 both first touches are one simultaneous impact (``coulomb``'s) and the
sequence goes on from there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..params import Params
from .contact import Strike, _frames, contact_solve
from .geometry import check_theta

#: Contacts closing later than this after the later first touch [s] are not counted: the
#: in-step strikes are those within 1 ms, and a catch reads omega after them.
WINDOW = 1.0e-3

#: At most this many impacts in one strike (a guard: each recontact's approach is a
#: fraction of the last, and the 352 in-step strikes of ``figures/cylinder-scatter.jsonl``
#: at 10-50 deg take 1-4 impacts, 3 or 4 in 69 of them).
MOST = 20


def _closing_time(q: np.ndarray, w: np.ndarray, Rr: float) -> float:
    """The first t > 0 at which the tip centre at ``q`` moving at ``w`` (the plane across
    the axis) is ``Rr`` from the axis while approaching it (inf: it does not close)."""
    a = float(w @ w)
    b = float(q @ w)
    if a == 0.0 or b >= 0.0:  # at rest relative to the axis, or moving away
        return math.inf
    c = float(q @ q) - Rr * Rr
    disc = b * b - a * c
    if disc < 0.0:  # passes by without touching
        return math.inf
    t = (-b - math.sqrt(disc)) / a
    return max(t, 0.0)


class _Sequence:
    """One strike's state between impacts: the cylinder's velocity V and spin W, and per
    contact in play its tip centre's place across the axis (``q``) and elevation."""

    def __init__(self, th: float, p: Params, tips: Sequence[np.ndarray], fall: float,
                 elevation: Sequence[float], fingers: dict, frozen: bool = False):
        self.th, self.p, self.fingers, self.frozen = th, p, fingers, frozen
        self.tips = [np.asarray(v, float) for v in tips]
        self.Rr = p.cylinder.radius + p.finger.tip_radius
        _, _, inward, ax, _ = _frames(th, p, None, (0.0, 0.0), (0.0, 0.0))
        self.out = [-np.asarray(n, float) for n in inward]  # h: outward, toward the tip
        self.ax = np.asarray(ax, float)
        self.phi = [float(elevation[0]), float(elevation[1])]
        self.q: list[np.ndarray | None] = [None, None]
        self.V = np.array([0.0, 0.0, -fall])
        self.W = np.zeros(3)
        self.impulse = [0.0, 0.0]
        self.impulse_n = [0.0, 0.0]
        self.mode = ["none", "none"]
        self.t = 0.0
        self.events: list[tuple[float, tuple[int, ...], float]] = []

    def _rho(self, i: int) -> np.ndarray:
        return _frames(self.th, self.p, None, (0.0, 0.0), tuple(self.phi))[1][i]

    def relative(self, i: int) -> np.ndarray:
        """Contact ``i``'s tip centre's velocity relative to the axis, across it (h, z)."""
        s = float(self._rho(i) @ self.ax)
        v = self.tips[i] - (self.V + np.cross(self.W, s * self.ax))
        return np.array([float(v @ self.out[i]), float(v[2])])

    def impact(self, active: Sequence[int]) -> None:
        """The contacts ``active`` (one, or both at once) struck at their elevations now."""
        tips: list = [self.tips[i] if i in active else None for i in (0, 1)]
        if len(active) == 1:
            rho = self._rho(active[0])
            v = tuple(self.V + np.cross(self.W, rho))  # the contact point's velocity
        else:
            v = tuple(self.V)  # both first touches at once: the cylinder not yet spinning
        s = contact_solve(self.th, self.p, tips, v, elevation=tuple(self.phi), **self.fingers)
        assert s.w_G is not None
        self.V = self.V + s.v_G
        self.W = self.W + s.w_G
        for i in active:
            self.impulse[i] += s.impulse[i]
            self.impulse_n[i] += s.impulse_n[i]
            if self.mode[i] == "none" and s.mode:
                self.mode[i] = s.mode[i]
            self.q[i] = self.Rr * np.array([math.cos(self.phi[i]), math.sin(self.phi[i])])
        self.events.append((self.t, tuple(active), float(-self.W[2])))

    def advance(self, dt: float) -> None:
        """Free flight for ``dt`` [s]: each contact in play's tip centre moves on."""
        self.t += dt
        for i in (0, 1):
            q = self.q[i]
            if q is not None:
                q = q + self.relative(i) * dt
                self.q[i] = q
                if not self.frozen:
                    self.phi[i] = math.atan2(float(q[1]), float(q[0]))

    def next_closing(self) -> tuple[float, int | None]:
        """The time to the next contact's closing and which (inf, None: none closes)."""
        best: tuple[float, int | None] = (math.inf, None)
        for i in (0, 1):
            q = self.q[i]
            if q is not None:
                t = _closing_time(q, self.relative(i), self.Rr)
                if t < best[0]:
                    best = (t, i)
        return best


def _run(th: float, p: Params, tip_velocities: Sequence[np.ndarray], stagger: float,
         fall: float, elevation, window: float, fingers: dict, frozen: bool = False) -> _Sequence:
    """The strike's sequence of impacts, played out (see :func:`cascade_solve`)."""
    st = _Sequence(th, p, tip_velocities, fall, elevation, fingers, frozen)
    if stagger == 0.0:
        st.impact((0, 1))
        second, t_second = None, 0.0
    else:
        first = 0 if stagger > 0 else 1
        st.impact((first,))
        second, t_second = 1 - first, abs(stagger)
    end = t_second + window
    while len(st.events) < MOST:
        dt, i = st.next_closing()
        if second is not None and st.t + dt >= t_second:
            st.advance(t_second - st.t)
            st.impact((second,))
            second = None
            continue
        if i is None or st.t + dt > end:
            break
        st.advance(dt)
        st.impact((i,))
    return st


def cascade_solve(theta: float, p: Params, tip_velocities: Sequence[np.ndarray], stagger: float,
                  fall: float, elevation=(0.0, 0.0), window: float = WINDOW,
                  frozen: bool = False, **fingers) -> Strike:
    r"""The strike as a sequence of impacts: F1 and F2's first touches ``stagger`` [s]
    apart (F2's minus F1's; 0: at once), then every contact that closes again within
    ``window`` of the later first touch (see the module docstring).

    ``tip_velocities``: F1's and F2's (x, y, z) [m/s], kept throughout; ``fall`` [m/s] the
    cylinder's fall speed before; ``elevation`` [rad] each contact's at its first touch;
    ``fingers``: ``inv_m_finger`` or ``finger_W`` as :func:`.contact.contact_solve` takes
    them; ``frozen`` holds each contact at its first touch's elevation (an experiment: what
    the fall's turning of the contacts adds). Returns omega toward the grasp and each
    finger's impulses summed over its impacts; ``mode`` is each finger's first impact's.
    """
    st = _run(abs(check_theta(theta)), p, tip_velocities, stagger, fall, elevation, window,
              fingers, frozen)
    return Strike("cascade", float(-st.W[2]), (st.impulse[0], st.impulse[1]),
                  (st.impulse_n[0], st.impulse_n[1]), st.V - np.array([0.0, 0.0, -fall]),
                  tuple(st.mode), st.W.copy())


def impacts(theta: float, p: Params, tip_velocities: Sequence[np.ndarray], stagger: float,
            fall: float, elevation=(0.0, 0.0), window: float = WINDOW,
            **fingers) -> list[tuple[float, tuple[int, ...], float]]:
    """:func:`cascade_solve`'s impacts in order: (time from the first touch [s], the
    fingers struck (0: F1, 1: F2), omega toward the grasp after it [rad/s])."""
    return list(_run(abs(check_theta(theta)), p, tip_velocities, stagger, fall, elevation,
                     window, fingers).events)
