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

    def refuse(self, p: Params | None = None, vision: str = "ideal", gui: bool = False,
               film: bool = False) -> None:
        """CatchplanError, in one line, for what this engine cannot do here: its package
        missing, parameters ``p`` it cannot simulate, rendered ``vision`` without a
        renderer, a ``gui`` or a ``film`` camera it does not have."""
        from catchplan.errors import CatchplanError

        cls = self.world_class()
        if gui and not cls.can_show:
            raise CatchplanError(f"--gui is pybullet's; run --engine {self.name} without it")
        if film and not cls.can_film:
            raise CatchplanError(f"--frames films with pybullet's renderer; run it without "
                                 f"--engine {self.name}")
        cls.require()
        if p is not None:
            cls.check_params(p)
        why = cls.render_unavailable() if vision == "render" else None
        if why:
            raise CatchplanError(why)


ENGINES: Registry[Engine] = Registry("engine")
ENGINES.register(Engine("pybullet", f"{__package__}.bullet_world", "BulletWorld", "sim",
                        "Bullet's impulse solver, Newton restitution (the reference)"))
ENGINES.register(Engine("mujoco", f"{__package__}.mujoco_world", "MujocoWorld", "mujoco",
                        "MuJoCo's soft contacts, elliptic cones, calibrated to e and mu"))
ENGINES.register(Engine("pybullet-fine", f"{__package__}.bullet_world", "FineBulletWorld", "sim",
                        "pybullet at 256 steps a tick without contact position correction: "
                        "the knock converged (5-10x slower)"))
ENGINES.register(Engine("pybullet-tiled", f"{__package__}.bullet_world", "TiledBulletWorld",
                        "sim", "pybullet with the palm's collision in 16 strips: a level landing "
                               "finds a contact point on each (not one for the palm)"))

#: The engine every command uses unless told otherwise.
DEFAULT_ENGINE = "pybullet"


def open_world(p: Params, engine: str = DEFAULT_ENGINE, substeps: int | None = None,
               gui: bool = False) -> World:
    """A new world on the named engine (its default substeps unless given)."""
    return ENGINES.get(engine).open(p, substeps=substeps, gui=gui)
