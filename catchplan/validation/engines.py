"""The physics engines a :class:`.world.World` can run on, registered by name.

``catchplan validate --engine``, ``sweep --engine`` and ``referee --engine`` read
:data:`ENGINES`; a new engine subclasses :class:`.world.World` in a module of its own and
registers an :class:`Engine` here, and every command offers it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any

from catchplan.params import Params
from catchplan.registry import Registry

from .world import World


@dataclass(frozen=True)
class Engine:
    """A registered engine: where its :class:`.world.World` lives, the extra that installs
    it, and what it is."""

    name: str
    module: str
    cls: str
    extra: str
    summary: str

    def world_class(self) -> type[World]:
        """The engine's world class (importing the engine's module, not yet the engine)."""
        return getattr(importlib.import_module(self.module), self.cls)

    def open(self, p: Params, substeps: int | None = None, gui: bool = False) -> World:
        """A new world of this engine (CatchplanError in one line if it is not installed);
        ``substeps`` defaults to the engine's for ``p``."""
        cls: Any = self.world_class()  # an engine's world takes gui=
        return cls(p, substeps=substeps or cls.default_substeps(p), gui=gui)

    def require(self) -> None:
        """CatchplanError, in one line saying what to install, where the engine is missing."""
        importlib.import_module(self.module).require()

    def check(self, p: Params) -> None:
        """CatchplanError, in one line, for parameters this engine cannot simulate."""
        importlib.import_module(self.module).check_params(p)

    def renders(self) -> str | None:
        """None if rendered vision works in this engine here, else why not (one line)."""
        return importlib.import_module(self.module).render_unavailable()


ENGINES: Registry[Engine] = Registry("engine")
ENGINES.register(Engine("pybullet", f"{__package__}.bullet_world", "BulletWorld", "sim",
                        "Bullet's impulse solver, Newton restitution (the reference)"))
ENGINES.register(Engine("mujoco", f"{__package__}.mujoco_world", "MujocoWorld", "mujoco",
                        "MuJoCo's soft contacts, elliptic cones, calibrated to e and mu"))

#: The engine every command uses unless told otherwise.
DEFAULT_ENGINE = "pybullet"


def open_world(p: Params, engine: str = DEFAULT_ENGINE, substeps: int | None = None,
               gui: bool = False) -> World:
    """A new world on the named engine (its default substeps unless given)."""
    return ENGINES.get(engine).open(p, substeps=substeps, gui=gui)
