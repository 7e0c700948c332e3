"""The documentation builds with warnings as errors: the guide, the results, the design
notes, the command reference from the click commands and the API reference from the
docstrings (a docstring that Sphinx cannot read fails this)."""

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
