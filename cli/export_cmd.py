"""``catchplan export``: the design for a controller, as a header-only C99 file."""

from __future__ import annotations

import click

from .common import (InputError, LiveChoice, load_params, note, out, param_options,
                     refuse_clashes)


def _exportable() -> list[str]:
    from catchplan import export

    return export.exportable()


@click.command("export", short_help="Write eq 12 and eq 13 as a header-only C99 file.")
@click.option("--lang", type=click.Choice(["c"]), default="c", show_default=True,
              help="Target language.")
@click.option("--model", default=None,
              help="Ball impact model, one whose C is printed from its sympy derivation  "
                   "[default: coulomb (the default model routh is solved numerically; "
                   "their q1d differ by up to 1.7 deg on the table's grid)].",
              type=LiveChoice(_exportable))
@click.option("-o", "--output", default=None, type=click.Path(dir_okay=False),
              help="The header file to write [default: stdout].")
@param_options
def command(lang, model, output, preset, config, sets):
    """Write catchplan_q1d (eq 13: the root angle for a wanted direction, as `catchplan
    table` reports it, or a code where it is unreachable) and catchplan_alpha (eq 12, the
    forward model) for the current parameter set and ball model as one header-only C99
    file: only <math.h>, no allocation, bounded loops, generated from the sympy derivation.

    \b
    Examples:
      catchplan export --lang c -o catchplan.h
      catchplan export --lang c --model paper --set contact.e=0.7 -o paper.h
      cc -O2 -c controller.c   # with #include "catchplan.h"; link with -lm
    """
    from catchplan import export
    from catchplan.versions import versions

    refuse_clashes({"-o": output}, {"--config": config})
    model = model or export.DEFAULT_EXPORT_MODEL
    p = load_params(preset, config, sets)
    changed = [k for k, s in p.sources.items() if s.kind in ("set", "config")]
    prov = (f"catchplan {versions()['catchplan']}, preset {p.preset}"
            + (f", changed: {', '.join(sorted(changed))}" if changed else "")
            + (f", config {config}" if config else ""))
    if lang != "c":
        raise InputError(f"--lang {lang!r}: only c")
    text = export.c_header(p, model, prov)
    if output is None:
        out(text)
        return
    from catchplan.io import write_text

    write_text(output, text)
    note(f"wrote {output}")
