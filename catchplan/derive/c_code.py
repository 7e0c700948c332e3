r"""The ball's knock printed as C99: the bodies of the exported header's
``catchplan__knock`` and ``catchplan__alpha_d1``, and the helpers they call.

Two kinds of model are printed:

* **derived** (``paper``, ``coulomb``): the whole knock is one sympy expression
  (:func:`catchplan.derive.ball.knock`), printed with its derivative in q1
  (:func:`catchplan.derive.ball.sensitivity`);
* **mobility** (``routh``, ``stronge``: :class:`catchplan.ball.models.MobilityBallModel`):
  the contact's geometry (eq 10, 11) and the knocking finger's mass matrix and tip
  Jacobian (:mod:`catchplan.derive.finger`) are printed from sympy; the contact-space
  inverse inertia :math:`W = J_c M^{-1} J_c^T` is a 3 x 3 Cholesky solve and the impact
  the piecewise closed form of :func:`catchplan.impulse.solve` (at most two sliding
  pieces), both written out in ``export_mobility.h``. The derivative in q1 is a forward
  difference (:data:`FD_STEP`): Newton's steps only need its sign and size.

:mod:`.codegen` prints them into ``catchplan/_generated/export_c.json`` with the rest of
the generated code; :func:`catchplan.outputs.export.c_header` puts them into the header, so the C
is generated here alone and the export only lays it out.
"""

from __future__ import annotations

from pathlib import Path

#: The outputs of the knock the C code needs, in this order.
C_OUTPUTS = ("alpha", "radicand", "v_n", "u_n", "tip_x", "tip_y", "ball_y")
#: The contact outputs a mobility model's knock reads, in this order (``catchplan__contact``).
CONTACT_C = ("tip_x", "tip_y", "ball_y", "radicand", "theta", "v_x", "v_y", "v_n", "u_n")
#: The finger entries a mobility model's knock reads (``catchplan__chain``): M's upper
#: triangle and the tip Jacobian's x and z rows, finger R with q0 = 0 and q2 = 90 deg.
CHAIN_C = ("M00", "M01", "M02", "M11", "M12", "M22", "Jx0", "Jx1", "Jx2", "Jz0", "Jz1", "Jz2")
#: The constants the printed finger reads beyond the ball's (``catchplan__<name>``): the
#: hand's, with the rotor split into its part on the links and on the joints.
HAND_C = ("link_radius", "housing_mass", "housing_inertia", "root_link_mass",
          "tip_link_mass", "rotor_links", "rotor_joints")
#: Step [rad] of the forward difference of a mobility model's U_alpha in q1.
FD_STEP = 1e-7
#: The restitution laws the mobility helpers know, as the C constant they are given.
LAW_C = {"newton": 0, "stronge": 1}

_MOBILITY_H = Path(__file__).with_name("export_mobility.h")


def derived_models() -> tuple[str, ...]:
    """The models whose whole knock is one sympy expression."""
    from . import ball as B

    return tuple(B.IMPACTS)


def mobility_models() -> dict[str, str]:
    """The registered mobility models (W of the finger's chain, impulse space) and the
    restitution law of each."""
    from ..ball.models import BALL_MODELS, MobilityBallModel

    return {m.name: m.law for m in BALL_MODELS if isinstance(m, MobilityBallModel)}


def models() -> tuple[str, ...]:
    """Every model this module prints."""
    return derived_models() + tuple(mobility_models())


def _printer():
    import sympy as sp
    from sympy.printing.c import C99CodePrinter

    pr = C99CodePrinter()

    def body(items: list, plain: dict) -> str:
        reps, reduced = sp.cse([sp.sympify(e).xreplace(plain) for e in items],
                               symbols=sp.numbered_symbols("x"))
        lines = [f"    const double {s} = {pr.doprint(e)};" for s, e in reps]
        return "\n".join(lines + [f"    out[{i}] = {pr.doprint(e)};" for i, e in enumerate(reduced)])

    return body


def knock_c(model: str) -> dict[str, str]:
    """The C of ``model``'s knock: ``helpers`` (functions the knock calls; empty for a
    derived model), ``knock`` (the body of ``catchplan__knock``: :data:`C_OUTPUTS`) and
    ``alpha_d1`` (the body of ``catchplan__alpha_d1``: the raw U_alpha and its derivative
    in q1, for Newton's steps), from q1, D and the constants (a few seconds)."""
    if model in derived_models():
        return _derived_c(model)
    laws = mobility_models()
    if model in laws:
        return _mobility_c(laws[model])
    raise ValueError(f"no C for ball model {model!r}; printed: {', '.join(models())}")


def _derived_c(model: str) -> dict[str, str]:
    import sympy as sp

    from . import ball as B

    body = _printer()
    plain = {s: sp.Symbol(n) for s, n in zip(B.ARGS, B.ARG_NAMES)}
    exprs = B.knock(model)
    derivative = B.sensitivity(model)["dalpha_dq1"]
    return {"helpers": "", "knock": body([exprs[k] for k in C_OUTPUTS], plain),
            "alpha_d1": body([exprs["alpha"], derivative], plain)}


def _mobility_c(law: str) -> dict[str, str]:
    import sympy as sp

    from . import ball as B
    from . import finger as F

    body = _printer()
    plain = {s: sp.Symbol(n) for s, n in zip(B.ARGS, B.ARG_NAMES)}
    contact = B.knock("paper")
    f_plain = {F.q1: sp.Symbol("q1"), F.L1: sp.Symbol("l1"), F.L2: sp.Symbol("l2"),
               F.r: sp.Symbol("link_radius"), F.m_h: sp.Symbol("housing_mass"),
               F.i_h: sp.Symbol("housing_inertia"), F.m1: sp.Symbol("root_link_mass"),
               F.m2: sp.Symbol("tip_link_mass"), F.rotor: sp.Symbol("rotor_links")}
    side = F.side_finger()
    at = {F.q0: 0, F.q2: sp.pi / 2}
    chain = [sp.sympify(side[k]).subs(at) for k in CHAIN_C]
    helpers = ("static inline void catchplan__contact(double q1, double D, double out[9]) {\n"
               "@LOCALS@\n" + body([contact[k] for k in CONTACT_C], plain) + "\n}\n\n"
               "static inline void catchplan__chain(double q1, double out[12]) {\n"
               "@LOCALS@\n" + body(chain, f_plain) + "\n}\n\n"
               + _MOBILITY_H.read_text())
    knock = f"    catchplan__mobility_knock(q1, D, {LAW_C[law]}, out);"
    alpha_d1 = ("    double o[7], p[7];\n"
                "    catchplan__knock(q1, D, o);\n"
                f"    catchplan__knock(q1 + {FD_STEP!r}, D, p);\n"
                "    out[0] = o[0];\n"
                f"    out[1] = catchplan__wrap(p[0] - o[0]) / {FD_STEP!r};")
    return {"helpers": helpers, "knock": knock, "alpha_d1": alpha_d1}
