"""Lint and types are part of the tests: ruff (rules in pyproject.toml) over the code, the
tests, the benchmarks and docs/ (its table script), and mypy over the whole package (catchplan.cli and
catchplan.validation included: they are plain sub-packages)."""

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
    r = _run([str(ruff), "check", "catchplan", "tests", "benchmarks", "docs", "experiments"])
    assert r.returncode == 0, r.stdout + r.stderr


def test_mypy_is_clean_and_sees_every_sub_package():
    r = _run([sys.executable, "-m", "mypy", "--no-error-summary", "-v"])
    assert r.returncode == 0, r.stdout + r.stderr
    for module in ("catchplan.cli.app", "catchplan.validation.episode", "catchplan.ball.inverse"):
        assert module in r.stderr, f"mypy did not check {module}"
