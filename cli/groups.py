"""Command groups that refuse a single-valued option given twice."""

from __future__ import annotations

import click


def _repeated(cmd: click.Command, args: list[str]) -> str | None:
    """The first single-valued option of ``cmd`` given twice in ``args`` (click would keep
    the last without a word), or None."""
    takes: dict[str, str] = {}
    for prm in cmd.params:
        if isinstance(prm, click.Option) and not prm.multiple and not prm.is_flag \
                and not prm.count:
            for opt in prm.opts:
                takes[opt] = prm.opts[-1] if prm.opts[-1].startswith("--") else opt
    seen: set[str] = set()
    it = iter(args)
    for arg in it:
        if arg == "--":
            break
        name = arg.split("=", 1)[0] if arg.startswith("--") else arg
        if name in takes:
            key = takes[name]
            if key in seen:
                return key
            seen.add(key)
            if "=" not in arg:
                next(it, None)  # its value, whatever it looks like
    return None


class OnceGroup(click.Group):
    """A group whose commands refuse a single-valued option given twice (click would keep
    the last without a word); nested groups (``catchplan plot``) are of this kind too."""

    def resolve_command(self, ctx, args):
        name, cmd, rest = super().resolve_command(ctx, args)
        if cmd is not None:
            twice = _repeated(cmd, list(rest))
            if twice is not None:
                raise click.UsageError(f"{twice} is given twice; it takes one value", ctx=ctx)
        return name, cmd, rest
