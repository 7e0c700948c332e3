"""Compile the derivations into plain numpy modules under ``catchplan/_generated/``.

Each expression set is lambdified once with ``cse=True``; the source sympy writes is saved
as a module together with a hash of the derivation it came from. The report that
``catchplan derive`` prints is rendered here too (``derive_report.json``), so the command
prints it without deriving, and so are the C bodies ``catchplan export --lang c`` prints
(``export_c.json``). Commands import that
module and pay nothing for sympy; ``tests/derive/test_codegen.py`` proves every module
fresh (same hash, same numbers as a new lambdify). Regenerate after changing a derivation::

    python -m catchplan.derive.codegen
"""

from __future__ import annotations

import hashlib
import inspect
import keyword
import re
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy
import sympy as sp

GENERATED = Path(__file__).resolve().parent.parent / "_generated"


@dataclass(frozen=True)
class Unit:
    """One function to generate: its name, argument symbols and names, outputs. With
    ``keep``, the function returns only those outputs: it is the whole set's function with
    every line the kept outputs do not need removed (:func:`prune`), so each value is
    computed by the same lines as in the whole set's, to the bit."""

    name: str
    args: Sequence[sp.Symbol]
    arg_names: Sequence[str]
    outputs: Callable[[], dict[str, sp.Expr]]
    keep: Sequence[str] = ()

    def output_names(self) -> tuple[str, ...]:
        return tuple(self.keep) or tuple(self.outputs())


def _units() -> dict[str, list[Unit]]:
    from . import ball
    from . import cylinder as cyl
    from . import finger
    from . import virtual_contact as vc

    units = {
        "ball": [
            *(Unit(f"knock_{name}", ball.ARGS, ball.ARG_NAMES, partial(ball.knock, name))
              for name in ball.IMPACTS),
            # the contact alone, pruned from paper's knock (every model's lines for it are
            # the same: tests/derive/test_codegen.py)
            Unit("knock_contact", ball.ARGS, ball.ARG_NAMES, partial(ball.knock, "paper"),
                 keep=ball.CONTACT_OUTPUTS),
        ],
        "ball_sensitivity": [
            Unit(f"sens_{name}", ball.ARGS, ball.ARG_NAMES, partial(ball.sensitivity, name))
            for name in ball.IMPACTS
        ],
        "cylinder": [
            Unit(f"strike_{form}", cyl.ARGS, cyl.ARG_NAMES, partial(cyl.outputs, form))
            for form in cyl.FORMS
        ],
        "ball_tip": [Unit("tip_geometry", ball.TIP_ARGS, ball.TIP_ARG_NAMES, ball.tip_geometry)],
        "finger": [Unit("finger_side", finger.ARGS, finger.ARG_NAMES, finger.outputs),
                   Unit("finger_side_block", finger.ARGS, finger.ARG_NAMES, finger.outputs,
                        keep=finger.ROOT_TIP_BLOCK)],
        "virtual_contact": [
            Unit("vc_full", vc.ARGS_FULL, vc.ARG_NAMES_FULL, vc.full_outputs),
            Unit("vc_root", vc.ARGS_ROOT, vc.ARG_NAMES_ROOT, vc.root_outputs),
            Unit("vc_base", vc.ARGS_BASE, vc.ARG_NAMES_BASE, vc.base_outputs),
        ],
    }
    return units


def derivation_hash(exprs: dict[str, sp.Expr], args: Sequence[sp.Symbol]) -> str:
    """A hash of the derivation: the exact expression trees and the argument order."""
    text = repr([str(a) for a in args]) + "".join(
        f"{k}={sp.srepr(v)};" for k, v in exprs.items())
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def function_source(unit: Unit) -> tuple[str, str, set[str]]:
    """The lambdified source of ``unit`` (renamed), its hash, and the numpy names it uses."""
    exprs = unit.outputs()
    plain = [sp.Symbol(n) for n in unit.arg_names]
    sub = dict(zip(unit.args, plain))
    body = [sp.sympify(v).xreplace(sub) for v in exprs.values()]
    f = sp.lambdify(plain, body, modules="numpy", cse=True)
    src = inspect.getsource(f).replace("_lambdifygenerated", unit.name, 1)
    names = set(re.findall(r"\b([A-Za-z_][A-Za-z0-9_]*)\b", src))
    names -= {unit.name, *unit.arg_names}
    used = {n for n in names if not keyword.iskeyword(n) and not re.fullmatch(r"x\d+", n)
            and hasattr(numpy, n)}
    if unit.keep:
        src = prune(src, [list(exprs).index(k) for k in unit.keep])
    outputs = ", ".join(repr(k) for k in unit.output_names())
    doc = (f'    """Generated from the derivation; returns ({outputs}), '
           f'in that order."""\n')
    head, _, rest = src.partition("\n")
    return f"{head}\n{doc}{rest}", derivation_hash(exprs, unit.args), used


def prune(src: str, keep: Sequence[int]) -> str:
    """A lambdified function's source returning only the outputs at ``keep`` (its return
    list's indices): the lines no kept output needs are dropped, every other line is kept
    as printed."""
    import ast

    fn = ast.parse(src).body[0]
    assert isinstance(fn, ast.FunctionDef)
    *assigns, ret = [n for n in fn.body if not (isinstance(n, ast.Expr)  # a docstring
                                                and isinstance(n.value, ast.Constant))]
    assert isinstance(ret, ast.Return) and isinstance(ret.value, ast.List)
    kept = [ret.value.elts[i] for i in keep]

    def names(node) -> set[str]:
        return {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}

    need = set().union(*(names(e) for e in kept))
    lines = src.splitlines()
    body = []
    for node in reversed(assigns):
        assert isinstance(node, ast.Assign) and len(node.targets) == 1
        target = node.targets[0]
        assert isinstance(target, ast.Name)
        if target.id in need:
            need |= names(node.value)
            body.append("\n".join(lines[node.lineno - 1:node.end_lineno]))
    indent = lines[ret.lineno - 1][:ret.col_offset]
    values = ", ".join(str(ast.get_source_segment(src, e)) for e in kept)
    head = "\n".join(lines[:fn.lineno])  # the def line
    return "\n".join([head, *reversed(body), f"{indent}return [{values}]"]) + "\n"


def module_text(module: str, units: Sequence[Unit]) -> str:
    parts, hashes, used = [], {}, set()
    for u in units:
        src, h, names = function_source(u)
        parts.append(src)
        hashes[u.name] = h
        used |= names
    imports = ", ".join(sorted(used))
    lines = [
        f'"""Generated by catchplan.derive.codegen from catchplan.derive.{module}: do not edit.',
        "",
        "Regenerate with ``python -m catchplan.derive.codegen``; a test proves it fresh.",
        '"""',
        "# fmt: off",
        "# ruff: noqa",
        f"from numpy import {imports}" if imports else "",
        "",
        f"HASHES = {hashes!r}",
        f"OUTPUTS = {{{', '.join(f'{u.name!r}: {u.output_names()!r}' for u in units)}}}",
        f"ARGS = {{{', '.join(f'{u.name!r}: {tuple(u.arg_names)!r}' for u in units)}}}",
        "",
    ]
    return "\n".join(lines) + "\n\n" + "\n\n".join(parts)


#: The derive report, rendered once (``catchplan derive`` prints it without sympy).
REPORT = "derive_report.json"


def report_text() -> str:
    """The report of every derived equation as ``catchplan derive`` prints it: text, LaTeX
    and JSON, in one JSON document."""
    import json

    from . import report

    eqs = report.all_equations()
    doc = {"text": report.to_text(eqs), "latex": report.to_text(eqs, latex=True),
           "json": report.to_json(eqs)}
    return json.dumps(doc, indent=1, sort_keys=True) + "\n"


#: The C bodies ``catchplan export --lang c`` prints from the knock's derivation, per model
#: (:func:`.c_code.knock_c`; the command reads them instead of printing anew).
EXPORT_C = "export_c.json"


def export_c_text() -> str:
    """Every exportable ball model's C (its helpers, the knock, and U_alpha with its
    derivative) as :func:`.c_code.knock_c` prints it, in one JSON document."""
    import json

    from . import c_code

    doc = {m: c_code.knock_c(m) for m in c_code.models()}
    return json.dumps(doc, indent=1, sort_keys=True) + "\n"


def generate(check: bool = False) -> list[str]:
    """Write (or with ``check``, compare) every generated module and the derive report;
    return the stale names."""
    stale = []
    GENERATED.mkdir(exist_ok=True)
    outputs: dict[str, Callable[[], str]] = {
        f"{module}.py": partial(module_text, module, units) for module, units in _units().items()}
    outputs[REPORT] = report_text
    outputs[EXPORT_C] = export_c_text
    for name, make in outputs.items():
        path = GENERATED / name
        text = make()
        old = path.read_text() if path.exists() else None
        if old != text:
            stale.append(name)
            if not check:
                path.write_text(text)
    return stale


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    check = "--check" in argv
    stale = generate(check=check)
    for s in stale:
        print(f"{'stale' if check else 'wrote'}: catchplan/_generated/{s}")
    return 1 if (check and stale) else 0


if __name__ == "__main__":
    raise SystemExit(main())
