"""Impact models, registered by name so that a new one slots in beside the others.

A ball model is a :class:`BallModel`: a name, a one-line description, and a numeric
function with the signature of the generated ``knock_*`` functions (arguments
:data:`catchplan._generated.ball.ARGS`, outputs :data:`BALL_OUTPUTS`). Register a third
with ``BALL_MODELS.register(BallModel(...))``; every command's ``--model`` choice reads
the registry.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Generic, TypeVar

from ._generated import ball as _gball
from .errors import CatchplanError

T = TypeVar("T")


class UnknownModel(CatchplanError):
    """A model name that is not registered."""


class Registry(Generic[T]):
    """Named objects of one kind, in registration order."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._items: dict[str, T] = {}

    def register(self, item: T, name: str | None = None) -> T:
        key = name or getattr(item, "name")
        if key in self._items:
            raise ValueError(f"{self.kind} {key!r} is already registered")
        self._items[key] = item
        return item

    def get(self, name: str) -> T:
        try:
            return self._items[name]
        except KeyError:
            raise UnknownModel(
                f"unknown {self.kind} {name!r}; available: {', '.join(self._items)}") from None

    def names(self) -> list[str]:
        return list(self._items)

    def __iter__(self) -> Iterator[T]:
        return iter(self._items.values())

    def __contains__(self, name: object) -> bool:
        return name in self._items


BALL_OUTPUTS = _gball.OUTPUTS["knock_paper"]


@dataclass(frozen=True)
class BallModel:
    """A ball impact model: post-impact state of the knock from (q1, D, parameters)."""

    name: str
    description: str
    function: Callable[..., list]
    has_stick: bool = False  # whether the model distinguishes sticking from slipping


BALL_MODELS: Registry[BallModel] = Registry("ball impact model")
BALL_MODELS.register(BallModel(
    "coulomb",
    "Newton restitution on the normal; Coulomb friction opposing the slip of the ball's "
    "contact point, ending at sticking; the ball spins (I = k M R^2)",
    _gball.knock_coulomb, has_stick=True))
BALL_MODELS.register(BallModel(
    "paper",
    "eq 7 as printed: friction impulse mu*N along +x_C whatever the slip; no ball spin",
    _gball.knock_paper))

#: The model commands use unless told otherwise: it is the physics.
DEFAULT_BALL_MODEL = "coulomb"
