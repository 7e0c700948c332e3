"""Lint and types are part of the tests: ruff (rules in pyproject.toml) over the code, the
tests, the benchmarks and the experiments, and mypy over the whole package. mypy knows no
package-directory mapping, so it checks the package as a wheel lays it out: a tree of links
in which cli/ and validation/ stand inside catchplan/ (``staged``)."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _run(args):
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_ruff_is_clean():
    ruff = Path(sys.executable).with_name("ruff")
    if not ruff.exists():
        pytest.fail("ruff is not installed; it is in the test extra: pip install -e '.[test]'")
    r = _run([str(ruff), "check", "catchplan", "cli", "validation", "tests", "benchmarks", "docs",
              "experiments"])
    assert r.returncode == 0, r.stdout + r.stderr


def staged(where: Path) -> Path:
    """``where``/catchplan: a link to each entry of catchplan/, and cli/ and validation/ linked
    in beside them, as the package-directory mapping in pyproject.toml installs them."""
    pkg = where / "catchplan"
    pkg.mkdir()
    for entry in (ROOT / "catchplan").iterdir():
        if entry.name != "__pycache__":
            (pkg / entry.name).symlink_to(entry)
    for folder in ("cli", "validation"):
        (pkg / folder).symlink_to(ROOT / folder)
    return pkg


def test_mypy_is_clean_and_sees_every_sub_package(tmp_path):
    staged(tmp_path)
    r = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
                        "--cache-dir", str(ROOT / ".mypy_cache"), "--no-error-summary", "-v"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    for module in ("catchplan.cli.app", "catchplan.validation.episode", "catchplan.ball.inverse"):
        assert module in r.stderr, f"mypy did not check {module}"
