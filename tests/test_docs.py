"""The documentation builds with warnings as errors: the guide, the results, the design
notes, the command reference from the click commands and the API reference from the
docstrings (a docstring that Sphinx cannot read fails this)."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_docs_build_without_a_warning(tmp_path):
    r = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                        str(ROOT / "docs"), str(tmp_path / "html")],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    commands = (tmp_path / "html" / "commands.html").read_text()
    assert "catchplan validate" in commands and "--strike-offset-ms" in commands
    api = (tmp_path / "html" / "api.html").read_text()
    assert "catchplan.validation.judge" in api and "catchplan.ball.inverse" in api


def test_every_result_table_is_the_records(tmp_path):
    """Each table that ``experiments/tables.py`` reads off the committed records stands, cell for
    cell, in README.md or docs/: a record regenerated without its table fails here."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("tables", ROOT / "experiments" / "tables.py")
    tables = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tables)
    docs = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    # a table may stand indented in a list item
    text = "\n".join(line.strip() for p in docs for line in p.read_text().split("\n"))
    missing = [name for name, make in tables.TABLES.items() if make() not in text]
    assert not missing, f"tables not in the docs as the records give them: {missing}"


#: Words by which a text speaks of the project's history rather than of itself (history
#: goes in CHANGELOG.md): a session, an issue number, a date.
HISTORY = re.compile(r"\b(this|last|the previous|an earlier) (stop|session)\b|\bstops? ago\b"
                     r"|\bissues? #?\d+\b|\b20\d\d-\d\d-\d\d\b", re.IGNORECASE)


def _product_texts():
    """The README, the docs, the code and the benchmarks (not CHANGELOG.md, not tests)."""
    yield ROOT / "README.md"
    yield from sorted((ROOT / "docs").glob("*.md"))
    for folder in ("catchplan", "cli", "validation", "experiments", "benchmarks", "figures"):
        for path in sorted((ROOT / folder).rglob("*")):
            if path.suffix in (".py", ".md", ".toml") and "_generated" not in path.parts:
                yield path


def test_the_product_speaks_of_itself_not_of_its_history():
    found = [f"{path.relative_to(ROOT)}:{i}: {m.group(0)!r}"
             for path in _product_texts()
             for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
             for m in [HISTORY.search(line)] if m]
    assert not found, found


def test_the_control_finds_history_words():
    """The pattern the test above relies on does find what it must refuse."""
    for text in ("as measured this stop", "since issue 12", "made on 2026-12-21",
                 "two stops ago", "the last session's code"):
        assert HISTORY.search(text), text
    assert not HISTORY.search("start:stop:step (stop included)")


def test_the_readme_is_for_users_and_the_design_notes_are_short():
    readme = (ROOT / "README.md").read_text().splitlines()
    design = (ROOT / "docs" / "design.md").read_text().splitlines()
    assert len(readme) <= 250, len(readme)
    assert len(design) <= 400, len(design)
    assert not (ROOT / "docs" / "probes").exists()
    assert [p.name for p in (ROOT / "docs").glob("*.py")] == ["conf.py"]  # Sphinx's alone
