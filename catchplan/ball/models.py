"""Ball impact models (paper sec. III-B): the contract, the registry, the two models.

A ball model is a :class:`BallImpactModel`: a name, a one-line description, whether it
tells sticking from slipping, and two numeric functions with the signature of the
generated code -- arguments :data:`ARGS` (``q1, D, l1, l2, base, tip_radius, R, V,
speed, e, mu, M, k, inv_m``, see :func:`catchplan.ball.model_args`), broadcasting over
arrays:

* ``knock(*args)`` returns the outputs :data:`OUTPUTS` of the knock (the tip, the
  contact angle of eq 10, the velocities, impulses, spin, stick flag and U_alpha of
  eq 12), in that order;
* ``sensitivity(*args)`` returns dU_alpha/dp for the parameters of
  :data:`catchplan._generated.ball_sensitivity.OUTPUTS` (None: not derived for this model).

Register another with ``BALL_MODELS.register(GeneratedBallModel(...))`` (or any object
that satisfies the protocol); ``table --model``, ``validate --model``, ``fit``, the plots
and the validation records read the registry.

* ``paper`` -- eq 7 exactly as printed (:func:`catchplan.derive.ball.eq7`).
* ``coulomb`` -- Newton restitution on the normal, Coulomb friction opposing the slip and
  ending at sticking, the ball free to spin
  (:func:`catchplan.derive.ball.coulomb_branches`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from .._generated import ball as _gball
from .._generated import ball_sensitivity as _gsens
from ..registry import Registry

#: Names of the numeric arguments of every ball model function, in order.
ARGS: tuple[str, ...] = _gball.ARGS["knock_paper"]
#: Names of the outputs of ``knock``, in order.
OUTPUTS: tuple[str, ...] = _gball.OUTPUTS["knock_paper"]
#: Names of the outputs of ``sensitivity``, in order.
SENSITIVITY_OUTPUTS: tuple[str, ...] = _gsens.OUTPUTS["sens_paper"]


@runtime_checkable
class BallImpactModel(Protocol):
    """What a ball impact model provides (see the module docstring)."""

    @property
    def name(self) -> str: ...

    @property
    def description(self) -> str: ...

    @property
    def has_stick(self) -> bool:
        """Whether the model tells sticking from slipping (the table's ``stick`` column)."""
        ...

    def knock(self, *args: Any) -> Sequence[Any]:
        """The knock's outputs :data:`OUTPUTS` for arguments :data:`ARGS`."""
        ...

    def sensitivity(self, *args: Any) -> Sequence[Any] | None:
        """dU_alpha/dp (:data:`SENSITIVITY_OUTPUTS`) for arguments :data:`ARGS`, or None."""
        ...


@dataclass(frozen=True)
class GeneratedBallModel:
    """A ball model made of plain functions (the generated ones, or a user's)."""

    name: str
    description: str
    knock_fn: Callable[..., Sequence[Any]]
    sensitivity_fn: Callable[..., Sequence[Any]] | None = None
    has_stick: bool = False  # whether the model distinguishes sticking from slipping

    def knock(self, *args: Any) -> Sequence[Any]:
        return self.knock_fn(*args)

    def sensitivity(self, *args: Any) -> Sequence[Any] | None:
        return None if self.sensitivity_fn is None else self.sensitivity_fn(*args)


BALL_MODELS: Registry[BallImpactModel] = Registry("ball impact model")
BALL_MODELS.register(GeneratedBallModel(
    "coulomb",
    "Newton restitution on the normal; Coulomb friction opposing the slip of the ball's "
    "contact point, ending at sticking; the ball spins (I = k M R^2)",
    _gball.knock_coulomb, _gsens.sens_coulomb, has_stick=True))
BALL_MODELS.register(GeneratedBallModel(
    "paper",
    "eq 7 as printed: friction impulse mu*N along +x_C whatever the slip; no ball spin",
    _gball.knock_paper, _gsens.sens_paper))

#: The model commands use unless told otherwise: it is the physics.
DEFAULT_BALL_MODEL = "coulomb"
