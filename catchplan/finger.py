r"""The simulated hand's fingers as rigid-body chains: mass matrix, tip Jacobian, mobility.

From the derivation :mod:`catchplan.derive.finger` (``sympy.physics.mechanics``,
generated code) and the ``finger.*``/``hand.*`` parameters the URDF is built from:

.. math:: W(q) = J(q)\, M(q)^{-1} J(q)^T, \qquad m_n = \frac{1}{n^T W n},

the contact-space inverse inertia of the fingertip point (3 x 3, world axes) and the mass
felt along a unit direction n. Fingers ``R`` and ``L`` (base rotation, root, tip) and
``M`` (root, tip; no base joint) sit as in :mod:`catchplan.validation.hand`: R at
x = -base with its joints about +y, L turned 180 deg about z, M at y = -middle offset with
its joints about -x. Joint angles are given as ``{joint name: rad}`` (``R_root`` ...);
missing joints are 0. A test compares M(q) with pybullet's ``calculateMassMatrix`` of the
generated URDF to 1e-9 and the mass felt with the simulator's to 1e-6.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ._generated import finger as _g
from .params import Params

#: The joints of each finger, in the order of its mass matrix.
JOINTS = {"R": ("R_base", "R_root", "R_tip"), "L": ("L_base", "L_root", "L_tip"),
          "M": ("M_root", "M_tip")}
#: Each finger's frame in the world: rotation about z [rad] (the finger's y is its joints').
TURN = {"R": 0.0, "L": math.pi, "M": math.pi / 2}


def _args(p: Params) -> list[float]:
    f, h = p.finger, p.hand
    rotor = 0.0 if h.rotor_armature else h.rotor_inertia  # on the links, or on the joints
    return [f.l1, f.l2, h.link_radius, h.housing_mass, h.housing_inertia, h.root_link_mass,
            h.tip_link_mass, rotor]


def _side(q0: float, q1: float, q2: float, p: Params) -> tuple[np.ndarray, np.ndarray]:
    """M and J of a side finger. With ``hand.rotor_armature`` the rotors sit on the joints:
    the links' M plus I_r on each diagonal entry, no coupling (a geared rotor)."""
    o = dict(zip(_g.OUTPUTS["finger_side"], _g.finger_side(q0, q1, q2, *_args(p))))
    M = np.array([[o["M00"], o["M01"], o["M02"]], [o["M01"], o["M11"], o["M12"]],
                  [o["M02"], o["M12"], o["M22"]]], dtype=float)
    if p.hand.rotor_armature:
        M = M + p.hand.rotor_inertia * np.eye(3)
    J = np.array([[o[f"J{a}{j}"] for j in range(3)] for a in "xyz"], dtype=float)
    return M, J


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def mass_matrix(finger: str, q: Mapping[str, float], p: Params) -> np.ndarray:
    """The finger's joint-space mass matrix (3 x 3 for R and L, 2 x 2 for M) [kg m^2]."""
    return chain(finger, q, p)[0]


def chain(finger: str, q: Mapping[str, float], p: Params) -> tuple[np.ndarray, np.ndarray]:
    """The finger's mass matrix and the Jacobian of its tip point in world axes (3 x n)."""
    names = JOINTS[finger]
    if finger == "M":
        M, J = _side(0.0, q.get(names[0], 0.0), q.get(names[1], 0.0), p)
        M, J = M[1:, 1:], J[:, 1:]
    else:
        M, J = _side(q.get(names[0], 0.0), q.get(names[1], 0.0), q.get(names[2], 0.0), p)
    return M, _rz(TURN[finger]) @ J


def mobility(finger: str, q: Mapping[str, float], p: Params) -> np.ndarray:
    """W = J M^-1 J^T: the tip point's velocity per unit impulse there [1/kg], world axes."""
    M, J = chain(finger, q, p)
    return J @ np.linalg.solve(M, J.T)


def effective_mass(finger: str, q: Mapping[str, float], direction, p: Params) -> float:
    """The mass [kg] felt at the fingertip point along ``direction`` (world): 1 / n^T W n."""
    n = np.asarray(direction, float)
    n = n / np.linalg.norm(n)
    return float(1.0 / (n @ mobility(finger, q, p) @ n))
