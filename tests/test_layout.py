"""The layout trap (docs/design.md): importing from the checkout's root and from the
installed package gives the same modules, and nothing but catchplan is installed."""

import os
import subprocess
import sys
from pathlib import Path

import catchplan

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = Path(sys.executable).with_name("catchplan")


def run(args, cwd):
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=120,
                          env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})


def test_subpackages_import_from_the_root():
    r = run([sys.executable, "-c",
             "import catchplan, catchplan.cli, catchplan.validation;"
             "print(catchplan.__file__); print(catchplan.cli.__file__)"], ROOT)
    assert r.returncode == 0, r.stderr
    pkg, cli = r.stdout.split()
    assert Path(pkg).parent == ROOT / "catchplan"
    assert Path(cli).parent == ROOT / "catchplan" / "cli"


def test_console_script_runs_from_the_root():
    r = run([str(SCRIPT), "--version"], ROOT)
    assert r.returncode == 0, r.stderr
    assert catchplan.__version__ in r.stdout


def test_python_m_pytest_collects_from_the_root():
    r = run([sys.executable, "-m", "pytest", "--collect-only", "-q", "tests/test_params.py"], ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "test_" in r.stdout


def test_no_top_level_cli_or_validation_is_installed(tmp_path):
    r = run([sys.executable, "-c",
             "import importlib.util as u; print(u.find_spec('cli'), u.find_spec('validation'));"
             "import catchplan.cli, catchplan.validation; print('ok')"], tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == ["None None", "ok"]


def test_plain_pytest_collects_from_the_root():
    exe = Path(sys.executable).with_name("pytest")
    r = run([str(exe), "--collect-only", "-q", "tests/test_params.py"], ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "test_" in r.stdout


def _code_lines(fn) -> int:
    """A function's lines from its ``def`` to its end, its docstring left out."""
    import ast

    n = fn.end_lineno - fn.lineno + 1
    first = fn.body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) \
            and isinstance(first.value.value, str):
        n -= first.end_lineno - first.lineno + 1
    return n


def test_no_function_in_validation_or_cli_is_longer_than_50_lines():
    import ast

    long = []
    for folder in ("validation", "cli"):
        for path in sorted((ROOT / "catchplan" / folder).glob("*.py")):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) \
                        and _code_lines(node) > 50:
                    long.append(f"{path.name}:{node.lineno} {node.name} ({_code_lines(node)})")
    assert not long, long
