"""The ball's knock printed as C99 from its sympy derivation: the bodies of the exported
header's ``catchplan__knock`` and ``catchplan__alpha_d1``.

:mod:`.codegen` prints them into ``catchplan/_generated/export_c.json`` with the rest of
the generated code; :func:`catchplan.export.c_header` puts them into the header, so the C
is generated here alone and the export only lays it out.
"""

from __future__ import annotations

#: The outputs of the knock the C code needs, in this order.
C_OUTPUTS = ("alpha", "radicand", "v_n", "u_n", "tip_x", "tip_y", "ball_y")


def knock_c(model: str) -> tuple[str, str]:
    """The bodies of ``catchplan__knock`` (the knock's outputs :data:`C_OUTPUTS`) and
    ``catchplan__alpha_d1`` (the raw U_alpha and its derivative in q1, for Newton's steps),
    from q1, D and the constants, printed from the sympy derivation (a few seconds)."""
    import sympy as sp
    from sympy.printing.c import C99CodePrinter

    from . import ball as B

    exprs = B.knock(model)
    plain = {s: sp.Symbol(n) for s, n in zip(B.ARGS, B.ARG_NAMES)}
    pr = C99CodePrinter()

    def body(items: list) -> str:
        reps, reduced = sp.cse([sp.sympify(e).xreplace(plain) for e in items],
                               symbols=sp.numbered_symbols("x"))
        lines = [f"    const double {s} = {pr.doprint(e)};" for s, e in reps]
        return "\n".join(lines + [f"    out[{i}] = {pr.doprint(e)};" for i, e in enumerate(reduced)])

    derivative = B.sensitivity(model)["dalpha_dq1"]
    return body([exprs[k] for k in C_OUTPUTS]), body([exprs["alpha"], derivative])
