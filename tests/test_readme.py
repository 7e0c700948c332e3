"""Every command the README shows runs as written: its options exist (click's own parser),
every file it reads exists from any working directory (or a row above makes it), and
each example's printed lines are what the command prints."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from catchplan.cli import cli
from catchplan.cli.common import InputPath

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def _commands() -> list[str]:
    """The README's commands in the order they appear: every backticked `catchplan ...`
    and every `$ catchplan ...` line, optional parts (``[--latex]``) taken."""
    found = re.findall(r"`(catchplan [^`]+)`|^\$ (catchplan .+)$", README, flags=re.M)
    out = []
    for span, shown in found:
        cmd = (span or shown).replace("[", "").replace("]", "")
        if cmd not in out:
            out.append(cmd)
    return out


def _leaf(args: list[str]) -> tuple[click.Command, str, list[str]]:
    """The command the words name (through the groups) and its own arguments."""
    cmd: click.Command = cli
    name = "catchplan"
    while isinstance(cmd, click.Group):
        word = args.pop(0)
        sub = cmd.get_command(click.Context(cmd), word)
        assert sub is not None, f"no command {word!r} under {name}"
        cmd, name = sub, f"{name} {word}"
    return cmd, name, args


def _files(cmd: click.Command, ctx: click.Context) -> tuple[list[str], list[str]]:
    """The files the parsed command reads (:class:`InputPath` values) and writes (other
    paths)."""
    reads, writes = [], []
    for param in cmd.params:
        value = ctx.params.get(param.name)
        if value is None or not isinstance(param.type, click.Path):
            continue
        values = list(value) if isinstance(value, tuple) else [value]
        (reads if isinstance(param.type, InputPath) else writes).extend(map(str, values))
    return reads, writes


def test_the_readme_shows_commands():
    assert len(_commands()) >= 20


def test_every_readme_command_parses_and_finds_what_it_reads(tmp_path, monkeypatch):
    """From a directory that is not the repository: every option exists and takes its
    value, and every file a command reads is a committed record (found through the
    checkout) or one a command above it writes."""
    monkeypatch.chdir(tmp_path)
    made: set[str] = set()
    for text in _commands():
        words = shlex.split(text)
        assert words[0] == "catchplan"
        cmd, name, args = _leaf(words[1:])
        try:
            ctx = cmd.make_context(name, list(args))
        except click.ClickException as exc:
            pytest.fail(f"README: `{text}`: {exc.format_message()}")
        reads, writes = _files(cmd, ctx)
        for path in reads:
            assert Path(path).exists() or path in made, f"README: `{text}` reads {path}"
        made.update(writes)


def _examples() -> list[tuple[str, list[str]]]:
    """Each `$ catchplan ...` line of a code block and the lines shown after it."""
    out = []
    for block in re.findall(r"```\n(.*?)```", README, flags=re.S):
        lines = block.splitlines()
        for i, line in enumerate(lines):
            if line.startswith("$ catchplan "):
                shown = []
                for after in lines[i + 1:]:
                    if after.startswith("$ ") or not after.strip():
                        break
                    shown.append(after)
                out.append((line[2:], shown))
    return out


@pytest.mark.parametrize("text,shown", _examples(), ids=[t for t, _ in _examples()])
def test_every_readme_example_prints_what_it_shows(text, shown):
    """A shown line ending in "..." is the start of the real one; others are the line."""
    assert shown
    r = CliRunner().invoke(cli, shlex.split(text)[1:])
    got = (r.stdout + r.stderr).splitlines()
    assert len(got) >= len(shown), (text, got)
    for want, real in zip(shown, got):
        if want.endswith("..."):
            assert real.startswith(want[:-3].rstrip()), (text, want, real)
        else:
            assert real == want, (text, want, real)
