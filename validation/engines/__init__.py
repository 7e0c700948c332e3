"""The physics engines a :class:`.world.World` runs on: one registration each.

An engine is a subclass of :class:`.world.World` in a module of its own and one
:class:`Engine` registered in :data:`ENGINES` with a loader, a function that imports that
module (not yet the engine's own package, which the world imports when it is built). The
engine's name appears in its registration alone: ``catchplan validate --engine``, ``sweep
--engine``, ``referee --engine``, the help texts and the figures' line styles read the
registry, so an engine registered from anywhere (a test file, a user's module) is offered
by every command.

Examples
--------
>>> from catchplan.validation.engines import ENGINES, DEFAULT_ENGINE
>>> DEFAULT_ENGINE in ENGINES.names()
True
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from catchplan.errors import CatchplanError
from catchplan.registry import Registry

from catchplan.params import Settings, register_settings, unregister_settings

if TYPE_CHECKING:
    from catchplan.params import Params

    from .world import Body, World

#: A figure's line style and marker for an engine that names none.
DEFAULT_STYLE = (":", "^")


@dataclass(frozen=True)
class Engine:
    """A registered engine.

    Parameters
    ----------
    name : str
        The name ``--engine`` takes; a world it opens carries it as ``world.engine``.
    load : callable
        ``load() -> type[World]``: imports the engine's module and returns its world class.
    extra : str
        The optional dependency that installs it (``pip install 'catchplan[extra]'``).
    summary : str
        What it is, in one line, for the help texts.
    style : tuple of str
        Its line style and marker in figures that compare engines.
    referee : bool
        Whether ``catchplan referee`` runs it unless ``--engine`` says otherwise.
    calibration : callable, optional
        ``calibration(p, pairs) -> (header, rows)``: the engine's contact calibration of the
        material ``pairs`` ((name, :class:`.world.Body`), each target's body, whose pair
        with the hand it is) for parameters ``p`` (``catchplan referee --calibration``), a
        line that says what the rows hold and a row per pair, where it has one.
    settings : catchplan.params.Settings, optional
        The engine's own parameters (``mujoco.*``), declared in a module that imports
        nothing of the engine; :func:`register` makes them parameters.
    """

    name: str
    load: Callable[[], type[World]]
    extra: str
    summary: str
    style: tuple[str, str] = DEFAULT_STYLE
    referee: bool = False
    calibration: Callable[[Params, list[tuple[str, Body]]],
                          tuple[str, list[dict]]] | None = None
    settings: Settings | None = None

    def world_class(self) -> type[World]:
        """The engine's world class, importing the engine's module (not yet the engine).

        Returns
        -------
        type
            A subclass of :class:`.world.World`.
        """
        return self.load()

    def open(self, p: Params, substeps: int | None = None, gui: bool = False) -> World:
        """A new world of this engine.

        Parameters
        ----------
        p : Params
            The parameter set the hand and the targets are built from.
        substeps : int, optional
            Physics steps per 1 ms tick (default the engine's for ``p``).
        gui : bool
            Open the engine's window.

        Returns
        -------
        World
            The world, ``world.engine`` this engine's name.

        Raises
        ------
        CatchplanError
            Where the engine is not installed (one line).
        """
        cls: Any = self.world_class()  # an engine's world takes gui=
        world = cls(p, substeps=substeps or cls.default_substeps(p), gui=gui)
        world.engine = self.name
        return world

    def refuse(self, p: Params | None = None, vision: str = "ideal", gui: bool = False,
               film: bool = False) -> None:
        """Refuse, in one line, what this engine cannot do here.

        Parameters
        ----------
        p : Params, optional
            Parameters it must be able to simulate.
        vision : str
            ``"render"`` needs a renderer.
        gui : bool
            Whether a window is asked for.
        film : bool
            Whether a filmstrip camera is asked for.

        Raises
        ------
        CatchplanError
            Its package missing, parameters it cannot simulate, rendered vision without a
            renderer, a window or a film camera it does not have.
        """
        cls = self.world_class()
        if gui and not cls.can_show:
            raise CatchplanError(f"--gui needs an engine with a window ({_those('can_show')}); "
                                 f"--engine {self.name} has none")
        if film and not cls.can_film:
            raise CatchplanError(f"--frames needs an engine that films any camera "
                                 f"({_those('can_film')}); --engine {self.name} renders only "
                                 f"the vision heads")
        cls.require()
        if p is not None:
            cls.check_params(p)
        why = cls.render_unavailable() if vision == "render" else None
        if why:
            raise CatchplanError(why)


def _those(capability: str) -> str:
    """The registered engines whose world has ``capability`` (a class flag), for messages."""
    return ", ".join(e.name for e in ENGINES if getattr(e.world_class(), capability)) or "none"


def _bullet() -> type[World]:
    from .bullet_world import BulletWorld

    return BulletWorld


def _bullet_fine() -> type[World]:
    from .bullet_world import FineBulletWorld

    return FineBulletWorld


def _bullet_tiled() -> type[World]:
    from .bullet_world import TiledBulletWorld

    return TiledBulletWorld


from .mujoco_settings import SETTINGS as MUJOCO_SETTINGS  # noqa: E402  (nothing of MuJoCo)


def _mujoco() -> type[World]:
    from .mujoco_world import MujocoWorld

    return MujocoWorld


def _mujoco_calibration(p: Params, pairs) -> tuple[str, list[dict]]:
    from .mujoco_world import calibration

    return calibration(p, pairs)


def _drake() -> type[World]:
    from .drake_world import DrakeWorld

    return DrakeWorld


def _drake_calibration(p: Params, pairs) -> tuple[str, list[dict]]:
    from .drake_world import calibration

    return calibration(p, pairs)


ENGINES: Registry[Engine] = Registry("engine")


def register(engine: Engine) -> Engine:
    """Register an engine, and its settings as parameters.

    Parameters
    ----------
    engine : Engine
        The engine.

    Returns
    -------
    Engine
        ``engine``.

    Raises
    ------
    ValueError
        Where its name or one of its settings' keys is already registered.
    """
    ENGINES.register(engine)
    if engine.settings is not None:
        try:
            register_settings(engine.settings)
        except ValueError:
            ENGINES.unregister(engine.name)
            raise
    return engine


def unregister(name: str) -> Engine:
    """Forget a registered engine and its settings (a test's, a plug-in's).

    Parameters
    ----------
    name : str
        The engine.

    Returns
    -------
    Engine
        The engine forgotten.
    """
    engine = ENGINES.unregister(name)
    if engine.settings is not None:
        unregister_settings(engine.settings.name)
    return engine


register(Engine("pybullet", _bullet, "sim",
                "Bullet's impulse solver, Newton restitution (the reference)",
                style=("-", "o"), referee=True))
register(Engine("mujoco", _mujoco, "mujoco",
                "MuJoCo's soft contacts, elliptic cones, calibrated to e and mu",
                style=("--", "s"), referee=True, calibration=_mujoco_calibration,
                settings=MUJOCO_SETTINGS))
register(Engine("drake", _drake, "drake",
                "Drake's MultibodyPlant: SAP solver, Hunt-Crossley point contacts, "
                "Coulomb friction, calibrated to e and mu (ideal vision)",
                style=("-.", "D"), calibration=_drake_calibration))
register(Engine("pybullet-fine", _bullet_fine, "sim",
                "pybullet at 256 steps a tick without contact position correction: "
                "the knock converged (5-10x slower)"))
register(Engine("pybullet-tiled", _bullet_tiled, "sim",
                "pybullet with the palm's collision in 16 strips: a level landing "
                "finds a contact point on each (not one for the palm)"))

#: The engine every command uses unless told otherwise.
DEFAULT_ENGINE = "pybullet"
#: The engine of the logs and documents that name none (written before a second engine).
LEGACY_ENGINE = "pybullet"


def foreign_settings(engine: str) -> set[str]:
    """The settings groups of every registered engine but ``engine``: parameters that do not
    touch a trial on it.

    Parameters
    ----------
    engine : str
        An engine's name (one not registered has no settings of its own).

    Returns
    -------
    set of str
        Group names (``{"mujoco"}`` for pybullet).
    """
    return {e.settings.name for e in ENGINES if e.settings is not None and e.name != engine}


def referees() -> list[str]:
    """The engines ``catchplan referee`` runs unless told.

    Returns
    -------
    list of str
        Their names, in registration order.
    """
    return [e.name for e in ENGINES if e.referee]


def styles() -> dict[str, tuple[str, str]]:
    """Every registered engine's line style and marker, for the figures.

    Returns
    -------
    dict of str to (str, str)
        (line style, marker) by engine name.
    """
    return {e.name: e.style for e in ENGINES}


def open_world(p: Params, engine: str = DEFAULT_ENGINE, substeps: int | None = None,
               gui: bool = False) -> World:
    """A new world on the named engine.

    Parameters
    ----------
    p : Params
        The parameter set the hand and the targets are built from.
    engine : str
        A registered engine (:data:`ENGINES`).
    substeps : int, optional
        Physics steps per 1 ms tick; the engine's own default unless given.
    gui : bool
        Open the engine's window (where it has one).

    Returns
    -------
    World
        The world, the hand at rest; a context manager that closes it.
    """
    return ENGINES.get(engine).open(p, substeps=substeps, gui=gui)
