"""The layout (docs/design.md, "Layout"): cli/ and validation/ sit at the top level and are
the import packages catchplan.cli and catchplan.validation; importing from the checkout's
root and from elsewhere gives the same modules, nothing but catchplan is installed, and the
wheel holds every package."""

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
    assert Path(cli).parent == ROOT / "cli"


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
        for path in sorted((ROOT / folder).rglob("*.py")):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) \
                        and _code_lines(node) > 50:
                    long.append(f"{path.name}:{node.lineno} {node.name} ({_code_lines(node)})")
    assert not long, long


def _packages(folder: Path, name: str) -> set[str]:
    """The import packages under ``folder`` (each directory with an ``__init__.py``)."""
    return {".".join([name, *d.relative_to(folder).parts]) for d in [folder, *folder.rglob("*")]
            if (d / "__init__.py").is_file() and "__pycache__" not in d.parts}


def test_the_wheel_holds_every_package_and_the_data(tmp_path):
    """A wheel built from the checkout lays cli/ and validation/ inside catchplan/, holds
    every package of the three folders and the package data, and nothing else."""
    import shutil
    import zipfile

    src = tmp_path / "src"  # a copy: setuptools builds in the source tree
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, src / name)
    for folder in ("catchplan", "cli", "validation"):
        shutil.copytree(ROOT / folder, src / folder,
                        ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    r = run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp_path), str(src)],
            ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    (wheel,) = tmp_path.glob("catchplan-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    top = {n.split("/")[0] for n in names}
    assert top == {"catchplan", f"catchplan-{catchplan.__version__}.dist-info"}, top
    want = (_packages(ROOT / "catchplan", "catchplan") | _packages(ROOT / "cli", "catchplan.cli")
            | _packages(ROOT / "validation", "catchplan.validation"))
    got = {n.rsplit("/", 1)[0].replace("/", ".") for n in names if n.endswith("/__init__.py")}
    assert got == want, sorted(want ^ got)
    for data in ("catchplan/py.typed", "catchplan/outputs/export_template.h",
                 "catchplan/presets/namiki2004.toml", "catchplan/_generated/derive_report.json",
                 "catchplan/presets/strategies/namiki2004-ball.toml"):
        assert data in names, data
    assert "catchplan/cli/app.py" in names and "catchplan/validation/episode.py" in names


# --- the layers' directions (docs/design.md, "Layout") ------------------------------------


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[0] in ("cli", "validation"):
        parts.insert(0, "catchplan")
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports_of(path: Path) -> set[str]:
    """Every module ``path`` imports, anywhere in it (a function's lazy imports too),
    relative imports resolved: ``from . import x`` counts as ``package.x``."""
    import ast

    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                base = ".".join(up + ([node.module] if node.module else []))
            out |= {base} | {f"{base}.{a.name}" for a in node.names}
    return out


def layer(module: str) -> str:
    """The layer of a module of the package: ``lower`` (the core's top-level modules,
    ``numerics``, ``_generated``), ``targets`` (the targets' registry), ``ball``,
    ``cylinder``, ``derive``, ``outputs``, ``validation``, ``cli``; "" outside catchplan."""
    parts = module.split(".")
    if parts[0] != "catchplan":
        return ""
    if len(parts) == 1 or parts[1] in ("numerics", "_generated", "presets"):
        return "lower"
    if parts[1] in ("ball", "cylinder", "derive", "outputs", "validation", "cli", "targets"):
        return parts[1]
    return "lower"


#: What each layer of the core must not import (the simulator's rooms are checked apart).
FORBIDDEN = {
    "lower": {"targets", "ball", "cylinder", "derive", "outputs", "validation", "cli"},
    "ball": {"targets", "cylinder", "outputs", "validation", "cli"},
    "cylinder": {"targets", "ball", "outputs", "validation", "cli"},
    "derive": {"targets", "outputs", "validation", "cli"},
    "targets": {"outputs", "validation", "cli"},
    "outputs": {"validation", "cli"},
    "validation": {"cli"},
}
#: The engines' own packages and the command line's: only their rooms import them.
OWNED = {"pybullet": {"validation"}, "mujoco": {"validation"}, "pydrake": {"validation"},
         "click": {"cli"}}


def _sources():
    for folder in ("catchplan", "cli", "validation"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            if "_generated" not in path.parts:
                yield path


def violations(module: str, imported: set[str]) -> list[str]:
    """What of ``imported`` module ``module`` must not import (:data:`FORBIDDEN`, :data:`OWNED`)."""
    mine, wrong = layer(module), []
    for name in sorted(imported):
        if layer(name) in FORBIDDEN.get(mine, ()):
            wrong.append(f"{module} ({mine}) imports {name} ({layer(name)})")
        top = name.partition(".")[0]
        if top in OWNED and mine not in OWNED[top]:
            wrong.append(f"{module} ({mine}) imports {top}")
    return wrong


def test_the_layers_import_one_way():
    wrong = []
    for path in _sources():
        wrong += violations(_module_name(path), imports_of(path))
    assert not wrong, "\n".join(wrong)


def test_the_layer_check_sees_a_wrong_import():
    """The control: imports against the direction are found, and the scan reads lazy and
    relative imports."""
    assert violations("catchplan.params", {"catchplan.ball.forward"})
    assert violations("catchplan.ball.inverse", {"catchplan.cylinder", "pybullet"}) and \
        len(violations("catchplan.ball.inverse", {"catchplan.cylinder", "pybullet"})) == 2
    assert violations("catchplan.outputs.plots", {"catchplan.validation.sweep"})
    assert violations("catchplan.validation.run", {"click"})
    assert not violations("catchplan.outputs.plots", {"catchplan.ball", "matplotlib"})
    plot_cmd = imports_of(ROOT / "cli" / "plot_cmd.py")  # lazy imports inside functions
    assert "catchplan.outputs.plots" in plot_cmd
    here = imports_of(ROOT / "catchplan" / "ball" / "inverse.py")  # relative imports
    assert "catchplan.params" in here and "catchplan.ball.forward" in here
