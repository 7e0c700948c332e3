r"""A finger of the simulated hand, derived with ``sympy.physics.mechanics`` (Lagrange).

The side finger of ``catchplan.validation.hand`` is a chain from the fixed palm: a base
rotation joint q0 about the palm's z, the root joint q1 and the tip joint q2 about the
housing's y (eq 11's angles: q1 = 0 is a vertical root link, q2 the tip link relative to
it). Bodies, exactly as the URDF holds them:

* the housing: mass ``hand.housing_mass``, inertia ``hand.housing_inertia`` on each axis;
* the root link: mass ``hand.root_link_mass``, its centre l1/2 along the link, the
  inertia of a solid cylinder of radius ``hand.link_radius`` and length l1
  (:math:`m(3r^2 + l^2)/12` across, :math:`m r^2/2` along);
* the tip link: the same with ``hand.tip_link_mass`` and l2;
* every link carries the reflected rotor inertia ``hand.rotor_inertia`` on all three of
  its principal axes (pybullet has no armature; the URDF adds it to the child link), so
  the tip link's rotor turns with the root joint as well: the root-tip entry of M holds
  one rotor, which a geared rotor on the joint itself would not add.

:func:`side_finger` gives the joint-space mass matrix M(q) (3 x 3) and the Jacobian of the
tip point (the tip sphere's centre, eq 11) in the finger's frame, whose z is up and whose
root and tip joints turn about y; the middle finger (no base joint) is its lower-right
2 x 2 block at q0 = 0, turned about z. The contact-space inverse inertia is
:math:`W = J M^{-1} J^T`, and the mass felt along a unit direction n is
:math:`1 / (n^T W n)` (:mod:`catchplan.finger`).
"""

from __future__ import annotations

from functools import cache

import sympy as sp
from sympy.physics.mechanics import (LagrangesMethod, Lagrangian, Point, ReferenceFrame,
                                     RigidBody, dynamicsymbols, inertia)

from ._random import seeded

q0, q1, q2 = sp.symbols("q_0 q_1 q_2", real=True)
L1, L2, r, m_h, i_h, m1, m2, rotor = sp.symbols("L_1 L_2 r m_h i_h m_1 m_2 I_r", positive=True)

#: Numeric argument order of the generated finger function.
ARGS = (q0, q1, q2, L1, L2, r, m_h, i_h, m1, m2, rotor)
ARG_NAMES = ("q0", "q1", "q2", "l1", "l2", "link_radius", "housing_mass", "housing_inertia",
             "root_link_mass", "tip_link_mass", "rotor_inertia")


def _cylinder(m, length):
    """Principal inertias (across, across, along) of a solid cylinder, plus the rotor."""
    across = m * (3 * r**2 + length**2) / 12
    return across + rotor, across + rotor, m * r**2 / 2 + rotor


@cache
@seeded
def side_finger() -> dict[str, sp.Expr]:
    """M(q) (entries ``M00`` ... ``M22``, upper triangle) and the tip point's Jacobian
    (``J{x,y,z}{0,1,2}``: d tip / d q_j in the finger's frame) of the side finger."""
    t0, t1, t2 = dynamicsymbols("t0 t1 t2")
    N = ReferenceFrame("N")
    A = N.orientnew("A", "Axis", (t0, N.z))
    B = A.orientnew("B", "Axis", (t1, A.y))
    C = B.orientnew("C", "Axis", (t2, B.y))
    base = Point("base")
    base.set_vel(N, 0)
    g1 = base.locatenew("g1", L1 / 2 * B.z)
    joint = base.locatenew("joint", L1 * B.z)
    g2 = joint.locatenew("g2", L2 / 2 * C.z)
    g1.v2pt_theory(base, N, B)
    joint.v2pt_theory(base, N, B)
    g2.v2pt_theory(joint, N, C)
    bodies = [RigidBody("housing", base, A, m_h, (inertia(A, i_h + rotor, i_h + rotor, i_h + rotor), base)),
              RigidBody("link1", g1, B, m1, (inertia(B, *_cylinder(m1, L1)), g1)),
              RigidBody("link2", g2, C, m2, (inertia(C, *_cylinder(m2, L2)), g2))]
    lm = LagrangesMethod(Lagrangian(N, *bodies), [t0, t1, t2])
    lm.form_lagranges_equations()
    plain = {t0: q0, t1: q1, t2: q2}
    M = lm.mass_matrix.subs(plain)
    tip = (L1 * B.z + L2 * C.z).to_matrix(N).subs(plain)
    J = tip.jacobian([q0, q1, q2])
    out = {f"M{i}{j}": sp.simplify(M[i, j]) for i in range(3) for j in range(i, 3)}
    for a, axis in enumerate("xyz"):
        for j in range(3):
            out[f"J{axis}{j}"] = sp.simplify(J[a, j])
    return out


#: The outputs of the side finger's root-tip block of M (they depend on the tip angle only),
#: generated also on their own (``finger_side_block``) for the ``compliant`` knock's steps.
ROOT_TIP_BLOCK = ("M11", "M12", "M22")


def outputs() -> dict[str, sp.Expr]:
    """What the generated module holds: :func:`side_finger`'s entries."""
    return side_finger()
