"""``catchplan export``: the design for a controller, as a header-only C99 file."""

from __future__ import annotations

import click

from .common import (InputError, LiveChoice, finger_text, load_params, note, out,
                     param_options, refuse_clashes)


def _exportable() -> list[str]:
    from catchplan.outputs import export

    return export.exportable()


@click.command("export", short_help="Write eq 12 and eq 13 as a header-only C99 file.")
@click.option("--lang", type=click.Choice(["c"]), default="c", show_default=True,
              help="Target language.")
@click.option("--model", default=None,
              help="Ball impact model: one with a closed or bounded-iteration form, its C "
                   "printed from the sympy derivation  [default: routh, as every command].",
              type=LiveChoice(_exportable))
@click.option("-o", "--output", default=None, type=click.Path(dir_okay=False),
              help="The header file to write [default: stdout].")
@param_options
def command(lang, model, output, preset, config, sets):
    """Write catchplan_q1d (eq 13: the root angle for a wanted direction, as `catchplan
    table` reports it, or a code where it is unreachable) and catchplan_alpha (eq 12, the
    forward model) for the current parameter set and ball model as one header-only C99
    file: only <math.h>, no allocation, bounded loops, generated from the sympy derivation
    (routh: the contact and the finger's mass matrix printed from it, W = J M^-1 J^T by a
    3 x 3 Cholesky solve, the impact in impulse space in closed form).

    \b
    Examples:
      catchplan export --lang c -o catchplan.h
      catchplan export --lang c --model paper --set contact.e=0.7 -o paper.h
      cc -O2 -c controller.c   # with #include "catchplan.h"; link with -lm
    """
    from catchplan.outputs import export
    from catchplan.versions import versions

    refuse_clashes({"-o": output}, {"--config": config})
    model = model or export.DEFAULT_EXPORT_MODEL
    p = load_params(preset, config, sets)
    changed = [k for k, s in p.sources.items() if s.kind in ("set", "config")]
    prov = (f"catchplan {versions()['catchplan']}, preset {p.preset}"
            + (f", changed: {', '.join(sorted(changed))}" if changed else "")
            + (f", config {config}" if config else "")
            + f"; {finger_text(p, model)}")
    if lang != "c":
        raise InputError(f"--lang {lang!r}: only c")
    text = export.c_header(p, model, prov)
    if output is None:
        out(text)
        return
    from catchplan.io import write_text

    write_text(output, text)
    note(f"wrote {output}")
