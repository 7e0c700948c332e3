"""The committed generated modules are fresh against the derivation."""

import importlib

import pytest

from catchplan.derive import codegen


@pytest.mark.parametrize("module,unit", [(m, u) for m, us in codegen._units().items() for u in us],
                         ids=lambda x: getattr(x, "name", x))
def test_generated_module_is_fresh(module, unit):
    gen = importlib.import_module(f"catchplan._generated.{module}")
    exprs = unit.outputs()
    assert gen.HASHES[unit.name] == codegen.derivation_hash(exprs, unit.args), (
        f"catchplan/_generated/{module}.py is stale: run python -m catchplan.derive.codegen")
    assert tuple(gen.OUTPUTS[unit.name]) == unit.output_names()
    assert tuple(gen.ARGS[unit.name]) == tuple(unit.arg_names)


def test_generated_code_does_not_import_sympy():
    """The commands' hot path imports none of the heavy packages; scipy.optimize (0.5 s)
    only where a command solves with it (a fit, the cylinder's strike plan)."""
    import subprocess
    import sys

    code = ("import sys, catchplan.ball, catchplan.targets, catchplan.cli;"
            "print(*(m in sys.modules for m in ('sympy', 'matplotlib', 'pybullet', "
            "'scipy.optimize')))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.split() == ["False", "False", "False", "False"]


def test_the_printed_export_c_is_fresh():
    """``catchplan export --lang c`` reads the C printed at code generation; it must be what
    the derivation prints today, and what the export uses (regenerate with python -m
    catchplan.derive.codegen)."""
    from catchplan.outputs import export
    from catchplan.derive.c_code import knock_c

    assert codegen.export_c_text() == (codegen.GENERATED / codegen.EXPORT_C).read_text(), (
        "catchplan/_generated/export_c.json is stale: run python -m catchplan.derive.codegen")
    assert export._knock_c("coulomb") == knock_c("coulomb")


def test_the_rendered_derive_report_is_fresh():
    """``catchplan derive`` prints the report rendered at code generation; it must be the
    derivation's of today (regenerate with python -m catchplan.derive.codegen)."""
    assert codegen.report_text() == (codegen.GENERATED / codegen.REPORT).read_text(), (
        "catchplan/_generated/derive_report.json is stale: run python -m catchplan.derive.codegen")


def test_prune_keeps_only_the_lines_the_kept_outputs_need_verbatim():
    src = ("def f(a, b):\n"
           "    x0 = a + b\n"
           "    x1 = x0*a\n"
           "    x2 = b**2\n"
           "    x3 = x2 + x0\n"
           "    return [x1, x3, x2 - 1, 0]\n")
    got = codegen.prune(src, [0, 3])
    assert got == "def f(a, b):\n    x0 = a + b\n    x1 = x0*a\n    return [x1, 0]\n"
    assert codegen.prune(src, [2]) == "def f(a, b):\n    x2 = b**2\n    return [x2 - 1]\n"
    documented = src.replace("):\n", '):\n    """Says what it returns."""\n', 1)
    assert codegen.prune(documented, [2]) == codegen.prune(src, [2])  # the docstring goes
    ns: dict = {}
    exec(codegen.prune(src, [1, 0]), ns)
    assert ns["f"](2.0, 3.0) == [14.0, 10.0]


def test_a_pruned_unit_is_its_whole_units_lines():
    """finger_side_block: every line of it is a line of finger_side (the same arithmetic),
    and it returns finger_side's M11, M12, M22 to the bit."""
    import inspect

    import numpy as np

    from catchplan._generated import finger as g

    whole = inspect.getsource(g.finger_side).splitlines()
    block = inspect.getsource(g.finger_side_block).splitlines()
    body = [ln for ln in block[2:] if not ln.lstrip().startswith("return")]
    assert body and set(body) <= set(whole)
    rng = np.random.default_rng(3)
    args = [rng.uniform(-2, 2, 500) for _ in range(3)] + [rng.uniform(0.01, 0.1, 500)
                                                          for _ in range(8)]
    e = dict(zip(g.OUTPUTS["finger_side"], g.finger_side(*args)))
    for name, v in zip(g.OUTPUTS["finger_side_block"], g.finger_side_block(*args)):
        assert np.asarray(v).tobytes() == np.asarray(e[name]).tobytes()


def test_every_generated_knocks_contact_is_knock_contacts_lines():
    """The models share knock_contact (pruned from paper's knock) for the contact: each
    generated knock, pruned to the same outputs, is the same code line for line, so its
    contact is knock_contact's to the bit."""
    import inspect

    from catchplan._generated import ball as g

    def body(src: str) -> list[str]:  # the lines after the def line, docstring left out
        return [ln for ln in src.splitlines()[1:] if not ln.lstrip().startswith('"""')]

    names = g.OUTPUTS["knock_contact"]
    shared = body(inspect.getsource(g.knock_contact))
    knocks = [n for n in g.OUTPUTS if n.startswith("knock_") and n != "knock_contact"]
    assert len(knocks) >= 2
    for n in knocks:
        src = inspect.getsource(getattr(g, n))
        pruned = codegen.prune(src, [g.OUTPUTS[n].index(k) for k in names])
        assert body(pruned) == shared, n
