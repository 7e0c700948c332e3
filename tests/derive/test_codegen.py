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
    assert tuple(gen.OUTPUTS[unit.name]) == tuple(exprs)
    assert tuple(gen.ARGS[unit.name]) == tuple(unit.arg_names)


def test_generated_code_does_not_import_sympy():
    """The commands' hot path imports none of the heavy packages; scipy.optimize (0.5 s)
    only where a command solves with it (the compliant model's damping, a fit)."""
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
    from catchplan import export

    assert codegen.export_c_text() == (codegen.GENERATED / codegen.EXPORT_C).read_text(), (
        "catchplan/_generated/export_c.json is stale: run python -m catchplan.derive.codegen")
    assert export._knock_c("coulomb") == export.knock_c("coulomb")


def test_the_rendered_derive_report_is_fresh():
    """``catchplan derive`` prints the report rendered at code generation; it must be the
    derivation's of today (regenerate with python -m catchplan.derive.codegen)."""
    assert codegen.report_text() == (codegen.GENERATED / codegen.REPORT).read_text(), (
        "catchplan/_generated/derive_report.json is stale: run python -m catchplan.derive.codegen")
