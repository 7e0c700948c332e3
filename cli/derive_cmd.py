"""``catchplan derive``: the paper's equations, derived with sympy from their premises."""

from __future__ import annotations

import click

from .common import FORMATS, dumps_json, out


@click.command("derive")
@click.option("--latex", is_flag=True, help="Print expressions as LaTeX (text format).")
@click.option("--format", "fmt", type=click.Choice([f for f in FORMATS if f != "csv"]),
              default="text", show_default=True,
              help="text, or json: the equations keyed by number (under \"equations\"), "
                   "each expression a sympy-parsable string.")
def command(latex, fmt):
    """Derive and print each equation, labelled with the paper's number.

    Shows eq 6 (premise), its finite-m solution (7m) and the rigid limit eq 7, eq 8-11,
    eq 12 under each impact model and the coulomb model's stick/slip branches; for each
    result, whether it equals the paper's printed form. Takes a few seconds (sympy).

    \b
    Examples:
      catchplan derive
      catchplan derive --latex
      catchplan derive --format json
    """
    cached = _rendered()
    if cached is not None:
        _print(cached["json"] if fmt == "json" else cached["latex" if latex else "text"], fmt)
        return
    from catchplan.derive import report

    eqs = report.all_equations()
    if fmt == "json":
        from catchplan.versions import versions

        # the derivation holds for every parameter set: no preset, no params
        out(dumps_json({"model": "all", "preset": None, "params": None, "versions": versions(),
                        "equations": report.to_json(eqs)}) + "\n")
    else:
        out(report.to_text(eqs, latex=latex))


def _rendered() -> dict | None:
    """The report rendered when the derivation was compiled (``catchplan/_generated``,
    proved fresh by a test), or None where it is missing."""
    from catchplan._generated import rendered

    return rendered("derive_report.json")


def _print(rendered, fmt: str) -> None:
    if fmt != "json":
        out(rendered)
        return
    from catchplan.versions import versions

    out(dumps_json({"model": "all", "preset": None, "params": None, "versions": versions(),
                    "equations": rendered}) + "\n")
