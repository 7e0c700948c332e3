r"""The finger's kinematics, eq 11 -- the one place it is written for numbers.

A planar finger of two links (``finger.l1``, ``finger.l2``), angles as in eq 11: q1 of the
root link from the vertical (+Y up), positive leaning toward the hand centre; q2 of the
tip link relative to the root link. Relative to the root joint, in the finger's plane
(first coordinate along the bend, second up):

.. math:: r_1 = l_1 (\sin q_1, \cos q_1), \qquad
          r_2 = r_1 + l_2 (\sin(q_1 + q_2), \cos(q_1 + q_2)).

Both catches hold the tip joint at q2 = 90 deg ("bent"); then the tip is
:math:`(l_1 \sin q_1 + l_2 \cos q_1,\; l_1 \cos q_1 - l_2 \sin q_1)`, it runs on a circle
of radius :math:`\sqrt{l_1^2 + l_2^2}` about the root, and its velocity is the Jacobian
:func:`bent_tip_jacobian` times the root speed. The symbolic form is
:func:`catchplan.derive.ball.eq11`, and the tests check these against it and against the
simulator's link states.

Scalars go through :mod:`math` (exact libm, the controller's 1 kHz path), arrays through
numpy; both broadcast.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def _sincos(q: Any) -> tuple[Any, Any]:
    if isinstance(q, (float, int)):
        return math.sin(q), math.cos(q)
    q = np.asarray(q, dtype=float)
    return np.sin(q), np.cos(q)


def joint_point(q1: Any, l1: float) -> tuple[Any, Any]:
    """The middle joint r_1 relative to the root joint [m] (eq 11's first term)."""
    s, c = _sincos(q1)
    return l1 * s, l1 * c


def finger_points(q1: float, q2: float, l1: float, l2: float) -> np.ndarray:
    """Root, middle joint and tip (eq 11) relative to the root joint, shape (3, 2) [m]."""
    jx, jy = joint_point(q1, l1)
    s, c = _sincos(q1 + q2)
    return np.array([[0.0, 0.0], [jx, jy], [jx + l2 * s, jy + l2 * c]])


def tip(q1: Any, q2: Any, l1: float, l2: float, root: tuple[Any, Any] = (0.0, 0.0)
        ) -> tuple[Any, Any]:
    """The tip point r_2 (eq 11), any q2, for the root joint at ``root`` [m]."""
    jx, jy = joint_point(q1, l1)
    s, c = _sincos(q1 + q2)
    return root[0] + jx + l2 * s, root[1] + jy + l2 * c


def tip_jacobian(q1: Any, q2: Any, l1: float, l2: float) -> tuple[tuple[Any, Any], ...]:
    """d(tip)/d(q1, q2) [m/rad]: rows (first, second coordinate), columns (q1, q2)."""
    s1, c1 = _sincos(q1)
    s12, c12 = _sincos(q1 + q2)
    return (l1 * c1 + l2 * c12, l2 * c12), (-l1 * s1 - l2 * s12, -l2 * s12)


def tip_and_jacobian(q1: Any, q2: Any, l1: float, l2: float,
                     root: tuple[Any, Any] = (0.0, 0.0)) -> tuple[tuple[Any, Any], tuple]:
    """:func:`tip` and :func:`tip_jacobian` at once, each angle's sine and cosine found
    once (the same operations, so the same bits as the two apart)."""
    s1, c1 = _sincos(q1)
    s12, c12 = _sincos(q1 + q2)
    jx, jy = l1 * s1, l1 * c1
    return ((root[0] + jx + l2 * s12, root[1] + jy + l2 * c12),
            ((l1 * c1 + l2 * c12, l2 * c12), (-l1 * s1 - l2 * s12, -l2 * s12)))


def bent_tip(q1: Any, l1: float, l2: float) -> tuple[Any, Any]:
    """The tip point with q2 = 90 deg relative to the root joint [m]."""
    s, c = _sincos(q1)
    return l1 * s + l2 * c, l1 * c - l2 * s


def bent_tip_jacobian(q1: Any, l1: float, l2: float) -> tuple[Any, Any]:
    """d(tip)/dq1 with q2 = 90 deg [m/rad]: the tip velocity per unit root speed."""
    s, c = _sincos(q1)
    return l1 * c - l2 * s, -l1 * s - l2 * c


def bent_radius(l1: float, l2: float) -> float:
    """Distance of the bent finger's tip from its root joint, sqrt(l1^2 + l2^2) [m]."""
    return math.hypot(l1, l2)
