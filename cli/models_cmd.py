"""``catchplan models``: every registered target and its impact models."""

from __future__ import annotations

import click

from .common import dumps_json, format_rows, out


@click.command("models", short_help="List the targets and their registered impact models.")
@click.option("--format", "fmt", type=click.Choice(["text", "csv", "json"]), default="text",
              show_default=True, help="Output format on stdout.")
def command(fmt):
    """List every target (what can be caught) and its registered impact models, with the
    default marked: the names `--target` and `--model` take everywhere.

    \b
    Example:
      catchplan models
    """
    from catchplan.targets import TARGETS

    rows = [{"target": t.name, "model": name, "default": name == t.default_model,
             "description": getattr(m, "description", "")}
            for t in TARGETS for name, m in t.models.items()]
    if fmt == "json":
        from catchplan.versions import versions

        out(dumps_json({"model": None, "preset": None, "params": None, "versions": versions(),
                        "targets": [{"name": t.name, "description": t.description,
                                     "axis": t.axis.key, "default_model": t.default_model}
                                    for t in TARGETS], "models": rows}) + "\n")
        return
    out(format_rows(rows, fmt, ["target", "model", "default", "description"],
                    header="registered targets and impact models"))
