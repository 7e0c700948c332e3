"""The public API carries numpydoc: every parameter named, every return described.

The public API is the package's top level, the targets' analytic homes (``ball``,
``cylinder``), the registries, the parameters, and the simulator's targets and engines
(their protocol, the :class:`World` interface and every registered engine's world). Each
function and class there, and each public method of those classes, passes numpydoc's own
validator for the checks below. A method that implements a documented contract -- a base
class's method, or a method of one of the package's protocols -- carries the contract's
documentation and is not checked again.
"""

from __future__ import annotations

import importlib
import inspect
from typing import Protocol

import pytest

numpydoc_validate = pytest.importorskip("numpydoc.validate")

from catchplan.ball.models import BallImpactModel, TipStateModel  # noqa: E402
from catchplan.cylinder.models import CylinderImpactModel  # noqa: E402
from catchplan.validation.engines import ENGINES  # noqa: E402
from catchplan.validation.targets.base import SimTarget  # noqa: E402

#: The modules whose public names are the API.
MODULES = ("catchplan", "catchplan.ball", "catchplan.cylinder", "catchplan.registry",
           "catchplan.targets", "catchplan.tables", "catchplan.params",
           "catchplan.validation.targets", "catchplan.validation.targets.base",
           "catchplan.validation.engines", "catchplan.validation.engines.world")
#: The contracts whose methods an implementation need not document again.
PROTOCOLS = (BallImpactModel, TipStateModel, CylinderImpactModel, SimTarget)
#: numpydoc's checks: no docstring; a parameter undocumented, unknown or undescribed; no
#: Returns or Yields section where there is a value.
CHECKS = {"GL08", "PR01", "PR02", "PR07", "RT01", "YD01"}


def _defined_here(module, name: str) -> bool:
    obj = getattr(module, name)
    return ((inspect.isfunction(obj) or inspect.isclass(obj))
            and getattr(obj, "__module__", "").startswith("catchplan"))


def _public(modname: str) -> list[object]:
    module = importlib.import_module(modname)
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")
                 and getattr(getattr(module, n), "__module__", None) == modname]
    return [getattr(module, n) for n in names if _defined_here(module, n)]


def api_objects() -> dict[str, object]:
    """Every public function and class of the API, by its qualified name."""
    out = {}
    for modname in MODULES:
        for obj in _public(modname):
            out[f"{obj.__module__}.{obj.__qualname__}"] = obj
    for engine in ENGINES:
        cls = engine.world_class()
        out[f"{cls.__module__}.{cls.__qualname__}"] = cls
    return out


def _is_protocol(cls: type) -> bool:
    return Protocol in getattr(cls, "__mro__", ()) or getattr(cls, "_is_protocol", False)


def _contracted(cls: type, name: str) -> bool:
    """Whether ``cls.name`` implements a documented contract (a base's or a protocol's)."""
    if any(name in vars(base) for base in cls.__mro__[1:] if base is not object):
        return True
    return not _is_protocol(cls) and any(name in vars(p) for p in PROTOCOLS)


def api_methods(objects: dict[str, object]) -> dict[str, bool]:
    """The public methods and properties of the API's classes that carry their own
    documentation, by qualified name; True for a property (it returns by being read)."""
    out = {}
    for qual, cls in objects.items():
        if not inspect.isclass(cls):
            continue
        for name, member in vars(cls).items():
            if name.startswith("_") or _contracted(cls, name):
                continue
            fn = member.fget if isinstance(member, property) else getattr(member, "__func__",
                                                                          member)
            if inspect.isfunction(fn) and fn.__name__ != "<lambda>":  # a field's default
                out[f"{qual}.{name}"] = isinstance(member, property)
    return out


def problems(qualname: str, is_property: bool = False, is_protocol: bool = False) -> list[str]:
    """numpydoc's findings among :data:`CHECKS` for one object."""
    found = []
    for code, text in numpydoc_validate.validate(qualname)["errors"]:
        if code not in CHECKS or (is_property and code == "RT01"):
            continue
        if is_protocol and code == "PR01":  # a protocol is never constructed
            continue
        found.append(f"{qualname}: {code} {text}")
    return found


def test_the_api_is_large_enough_to_mean_something():
    objects = api_objects()
    assert len(objects) >= 90
    assert len(api_methods(objects)) >= 100


def test_every_public_function_and_class_has_numpydoc():
    found = []
    for qual, obj in api_objects().items():
        found += problems(qual, is_protocol=inspect.isclass(obj) and _is_protocol(obj))
    assert not found, "\n".join(found)


def test_every_public_method_has_numpydoc():
    found = []
    for qual, is_prop in api_methods(api_objects()).items():
        found += problems(qual, is_property=is_prop)
    assert not found, "\n".join(found)


def undocumented(x, y=1.0):
    """Scale x by y."""
    return x * y


def documented(x, y=1.0):
    """Scale x by y.

    Parameters
    ----------
    x : float
        The value.
    y : float
        The factor.

    Returns
    -------
    float
        x y.
    """
    return x * y


def test_the_check_fails_where_it_should():
    """The control: a docstring without its sections is found, one with them is not."""
    here = f"{__name__}.undocumented"
    codes = {p.split(": ")[1].split()[0] for p in problems(here)}
    assert codes == {"PR01", "RT01"}
    assert problems(f"{__name__}.documented") == []


#: The modules whose docstrings hold examples (``>>>``); a test runs each one.
EXAMPLE_MODULES = ("catchplan.params", "catchplan.ball.inverse", "catchplan.validation.engines",
                   "catchplan.validation.referee")


@pytest.mark.parametrize("modname", EXAMPLE_MODULES)
def test_the_examples_give_what_they_show(modname):
    import doctest

    result = doctest.testmod(importlib.import_module(modname), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0


def test_every_module_with_examples_is_run():
    """No example escapes :func:`test_the_examples_give_what_they_show`."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    found = set()
    for folder, package in (("catchplan", "catchplan"), ("validation", "catchplan.validation"),
                            ("cli", "catchplan.cli")):
        for path in (root / folder).rglob("*.py"):
            if "_generated" in path.parts or ">>> " not in path.read_text("utf-8"):
                continue
            parts = path.relative_to(root / folder).with_suffix("").parts
            found.add(".".join((package, *parts)).removesuffix(".__init__"))
    assert found == set(EXAMPLE_MODULES)
