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
from typing import TypeVar

import numpy as np

from ._generated import finger as _g
from .params import Params

#: The joints of each finger, in the order of its mass matrix.
JOINTS = {"R": ("R_base", "R_root", "R_tip"), "L": ("L_base", "L_root", "L_tip"),
          "M": ("M_root", "M_tip")}
#: Each finger's frame in the world: rotation about z [rad] (the finger's y is its joints').
TURN = {"R": 0.0, "L": math.pi, "M": math.pi / 2}


#: The hand parameters a finger's dynamics take, in the order of :func:`side_chain` after
#: the angles and the link lengths (``finger.l1``, ``finger.l2``).
HAND_ARGS = ("link_radius", "housing_mass", "housing_inertia", "root_link_mass",
             "tip_link_mass", "rotor_inertia", "rotor_armature")


V = TypeVar("V")

#: The keys the simulator sets from others (:func:`simulated`): a set-up differing only
#: there runs the same trials.
SIMULATOR_SETS = {"finger.tip_radius": "hand.link_radius"}


def as_simulated(flat: Mapping[str, V]) -> dict[str, V]:
    """Flat parameters (``{key: value}``, a record's or :meth:`Params.as_dict`'s) as the
    simulator reads them: each key of :data:`SIMULATOR_SETS` at the value it is set from,
    a key the parameters folded into others (:data:`.params.FOLDED`) left out, so two
    set-ups compare equal where their trials are the same."""
    from .params import FOLDED

    out = {k: v for k, v in flat.items() if k not in FOLDED}  # read as their keys say
    for key, source in SIMULATOR_SETS.items():
        if source in out:
            out[key] = out[source]
    return out


def simulated(p: Params) -> Params:
    """``p`` with the simulated hand's fingertip: the design's ``finger.tip_radius`` (the
    paper's point tip by default) set to the generated hand's link radius
    (``hand.link_radius``), the one place the simulator's finger is derived from the
    parameters. Each target adds what its own plan needs (the ball the effective mass along
    the knock's normal, the cylinder the strikers' spacing)."""
    return p.replace({"finger.tip_radius": p.hand.link_radius}, source="simulator",
                     note="fingertip sphere of the generated hand")


#: How a model takes the finger's yielding at the contact (its ``finger_dynamics``):
#: ``chain`` the hand's own chain (W = J M^-1 J^T from ``hand.*``), ``effective_mass`` one
#: scalar mass at the tip (``finger.effective_mass``; inf: rigid).
DYNAMICS = ("chain", "effective_mass")


def describe(p: Params, dynamics: str = "effective_mass") -> str:
    """The finger a plan is for, in one phrase for the header of an output: its tip and
    how it yields (:data:`DYNAMICS`), and where the tip is not the simulated hand's."""
    f = p.finger
    tip = "point tip" if f.tip_radius == 0 else f"{f.tip_radius * 1000:g} mm tip"
    if dynamics == "chain":
        mass = "the hand's chain mobility J M^-1 J^T (hand.*)"
    elif math.isinf(f.effective_mass):
        mass = "rigid (finger.effective_mass inf)"
    else:
        mass = f"{f.effective_mass * 1000:g} g at the tip (finger.effective_mass)"
    text = f"finger: {tip}, {mass}"
    if f.tip_radius != p.hand.link_radius:
        text += f"; not the simulated hand's {p.hand.link_radius * 1000:g} mm tip"
    return text


def hand_args(p: Params) -> dict[str, float]:
    """:data:`HAND_ARGS` from ``p.hand``."""
    return {name: float(getattr(p.hand, name)) for name in HAND_ARGS}


def side_entries(q0, q1, q2, l1, l2, link_radius, housing_mass, housing_inertia,
                 root_link_mass, tip_link_mass, rotor_inertia, rotor_armature) -> dict:
    """The side finger's M entries (``M00`` ... ``M22``, upper triangle) and tip Jacobian
    entries (``Jx0`` ... ``Jz2``) in its own frame, broadcast over every argument. With
    ``rotor_armature`` (1) the rotors sit on the joints: the links' M plus I_r on each
    diagonal entry, no coupling (a geared rotor); with 0 they are on the links, as the URDF
    holds them."""
    on_links, extra = _rotors(rotor_inertia, rotor_armature)
    out = _g.finger_side(q0, q1, q2, l1, l2, link_radius, housing_mass, housing_inertia,
                         root_link_mass, tip_link_mass, on_links)
    e = dict(zip(_g.OUTPUTS["finger_side"], out))
    for k in ("M00", "M11", "M22"):
        e[k] = e[k] + extra
    return e


def side_block(q2, l1, l2, link_radius, housing_mass, housing_inertia, root_link_mass,
               tip_link_mass, rotor_inertia, rotor_armature) -> tuple:
    """The root-tip block of the side finger's M, ``(M11, M12, M22)``: :func:`side_entries`'
    values to the bit (the generated ``finger_side_block`` is ``finger_side`` with the other
    outputs' lines removed), without computing the rest. M22 is the same at every q2."""
    on_links, extra = _rotors(rotor_inertia, rotor_armature)
    m11, m12, m22 = _g.finger_side_block(0.0, 0.0, q2, l1, l2, link_radius, housing_mass,
                                         housing_inertia, root_link_mass, tip_link_mass,
                                         on_links)
    return m11 + extra, m12, m22 + extra


def _rotors(rotor_inertia, rotor_armature):
    """The rotor inertia on the links, and on each joint's diagonal (``rotor_armature``)."""
    arm = np.asarray(rotor_armature, dtype=float)
    return (np.where(arm != 0.0, 0.0, rotor_inertia), np.where(arm != 0.0, rotor_inertia, 0.0))


def side_chain(q0, q1, q2, l1, l2, *hand) -> tuple[np.ndarray, np.ndarray]:
    """M (..., 3, 3) and the tip point's J (..., 3, 3) of a side finger in its own frame
    (:func:`side_entries` as matrices; ``hand`` is :data:`HAND_ARGS`)."""
    e = side_entries(q0, q1, q2, l1, l2, *hand)
    shape = np.broadcast_shapes(*(np.shape(v) for v in e.values()))
    e = {k: np.broadcast_to(np.asarray(v, dtype=float), shape) for k, v in e.items()}
    M = np.stack([np.stack([e["M00"], e["M01"], e["M02"]], -1),
                  np.stack([e["M01"], e["M11"], e["M12"]], -1),
                  np.stack([e["M02"], e["M12"], e["M22"]], -1)], -2)
    J = np.stack([np.stack([e[f"J{a}{j}"] for j in range(3)], -1) for a in "xyz"], -2)
    return M, J


def _side(q0: float, q1: float, q2: float, p: Params) -> tuple[np.ndarray, np.ndarray]:
    """M and J of a side finger at one posture (:func:`side_chain` with ``p``'s hand)."""
    return side_chain(q0, q1, q2, p.finger.l1, p.finger.l2, *hand_args(p).values())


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


def knock_mobility(q1, theta, tip_radius, l1, l2, *hand,
                   q2=math.pi / 2) -> tuple[np.ndarray, ...]:
    r"""The knocking finger's mobility at the ball's contact, in the contact frame
    :math:`\Sigma_C` of the knock (:mod:`catchplan.ball`): ``(W_tt, W_tn, W_nn)`` [1/kg].

    Finger R with its base joint at 0 and the tip joint at ``q2`` (90 deg, eq 11, unless
    told), every joint free
    during the knock (the servo's torque is clipped at ``hand.torque_limit``: over a knock
    it adds far less than the ball's impulse). The contact is the material point of the
    tip link at ``tip_radius`` along the normal :math:`n = (\sin\theta, \cos\theta)` from the
    tip point, so its Jacobian is the tip point's plus the tip link's turn,
    :math:`J_c = J + r\,(\hat y \times n)`, whose tangential row gains :math:`r` on the
    root and tip columns. :math:`W = J_c M^{-1} J_c^T` with t = x_C, n = y_C. ``hand`` is
    :data:`HAND_ARGS`, broadcast like the rest.
    """
    M, J = side_chain(0.0, q1, q2, l1, l2, *hand)
    th = np.asarray(theta, dtype=float)
    c, s = np.cos(th)[..., None], np.sin(th)[..., None]
    r = np.asarray(tip_radius, dtype=float)[..., None]
    turn = np.array([0.0, 1.0, 1.0])
    J_t = c * J[..., 0, :] - s * J[..., 2, :] + r * turn
    J_n = s * J[..., 0, :] + c * J[..., 2, :]
    Jc = np.stack(np.broadcast_arrays(J_t, J_n), -2)  # (..., 2, 3)
    M = np.broadcast_to(M, Jc.shape[:-2] + (3, 3))
    X = np.linalg.solve(M, np.swapaxes(Jc, -1, -2))  # M^-1 Jc^T, (..., 3, 2)
    W = Jc @ X
    return W[..., 0, 0], W[..., 0, 1], W[..., 1, 1]


def _joint_axes(finger: str, q: Mapping[str, float]) -> np.ndarray:
    """The finger's joint axes in world axes, as the columns of its angular Jacobian (3 x n):
    the side fingers' base joint about z, then root and tip about the finger's y turned by
    the base angle; the middle finger's root and tip about its y."""
    names = JOINTS[finger]
    if finger == "M":
        a = _rz(TURN["M"]) @ np.array([0.0, 1.0, 0.0])
        return np.stack([a, a], axis=1)
    a = _rz(TURN[finger] + q.get(names[0], 0.0)) @ np.array([0.0, 1.0, 0.0])
    return np.stack([np.array([0.0, 0.0, 1.0]), a, a], axis=1)


def point_chain(finger: str, q: Mapping[str, float], offset,
                p: Params) -> tuple[np.ndarray, np.ndarray]:
    r"""The finger's mass matrix M (n x n) and the linear Jacobian J_c (3 x n, world axes)
    of the tip link's material point at ``offset`` (world, [m]) from the tip point:
    :math:`J_c = J - [d]_\times J_\omega`, the tip point's Jacobian plus the link's turn
    (its angular Jacobian, :func:`_joint_axes`)."""
    M, J = chain(finger, q, p)
    d = np.asarray(offset, dtype=float)
    skew = np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
    return M, J - skew @ _joint_axes(finger, q)


def point_mobility(finger: str, q: Mapping[str, float], offset, p: Params) -> np.ndarray:
    r"""W = J_c M^-1 J_c^T [1/kg] (3 x 3, world axes) of the tip link's material point at
    ``offset`` from the tip point (:func:`point_chain`)."""
    M, Jc = point_chain(finger, q, offset, p)
    return Jc @ np.linalg.solve(M, Jc.T)
