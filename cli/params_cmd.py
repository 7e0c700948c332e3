"""``catchplan params``: every parameter key with unit, value and source."""

from __future__ import annotations

import math

import click

from .common import dumps_json, format_rows, load_params, out, param_options


@click.command("params", short_help="List every parameter with unit, value, range and source.")
@click.option("--format", "fmt", type=click.Choice(["text", "csv", "json", "toml"]),
              default="text", show_default=True,
              help="toml writes a config file to edit and pass back with --config.")
@param_options
def command(fmt, preset, config, sets):
    """List every parameter key with its unit, value, valid range and source.

    \b
    Examples:
      catchplan params
      catchplan params --format toml > my.toml   # edit, then: catchplan table --config my.toml
      catchplan params --set contact.mu=0.5 --format json
    """
    from catchplan import params as P

    p = load_params(preset, config, sets)
    if fmt == "toml":
        out(P.to_toml(p))
        return
    rows = []
    for key, spec in P.SPECS.items():
        v = p.get(key)
        src = p.sources.get(key, P.Source("default"))
        rows.append({"key": key, "value": v if not math.isinf(v) else "inf", "unit": spec.unit,
                     "range": spec.range_text(), "source": src.kind, "note": src.note})
    if fmt == "json":
        from catchplan.versions import versions

        out(dumps_json({"model": None, "preset": p.preset, "params": rows,
                        "versions": versions()}) + "\n")
        return
    out(format_rows(rows, fmt, ["key", "value", "unit", "range", "source", "note"],
                    header=f"preset {p.preset}; SI units", digits={"value": 6}))
