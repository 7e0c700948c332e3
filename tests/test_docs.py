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
