"""The MuJoCo engine's own settings: the ``mujoco.*`` parameters.

They belong to the engine, not to the set-up of the paper: :data:`SETTINGS` declares each
key's unit, range, meaning and default, and the engine's registration
(:mod:`catchplan.validation.engines`) makes them parameters (``--set mujoco.impratio=5``,
config files, sweeps, records). :class:`.mujoco_world.Solver` is what reads them. This
module imports nothing of MuJoCo, so the keys are known before any world is built.
"""

from __future__ import annotations

from dataclasses import dataclass

from catchplan.params import Folded, Settings, Source, Spec


@dataclass(frozen=True)
class Mujoco:
    """The MuJoCo engine's contact (:class:`.mujoco_world.Solver` reads it)."""

    elliptic: float
    fast_friction: float
    friction_ms: float
    impratio: float


def _assumed(value: float, note: str) -> tuple[float, Source]:
    return value, Source("assumed", note)


#: ``mujoco.contact_ms`` [ms] was every MuJoCo pair's contact time; now each pair's is its
#: target's (``contact.duration``, ``cylinder.duration``), and the steps follow the
#: shortest.
CONTACT_MS = Folded(("contact.duration", "cylinder.duration"), lambda d: 1e3 * min(d),
                    "each pair's own contact time")

SETTINGS = Settings(
    "mujoco", Mujoco,
    (Spec("mujoco.elliptic", "1", "MuJoCo engine: friction cone, 1 elliptic, 0 pyramidal",
          choices=(0.0, 1.0)),
     Spec("mujoco.fast_friction", "1", "MuJoCo engine: 1 gives friction its own fast "
          "reference (solreffriction, 2 steps), so that it reaches the Coulomb limit within "
          "an impact; 0 leaves it on the contact's slow one", choices=(0.0, 1.0)),
     Spec("mujoco.friction_ms", "ms", "MuJoCo engine: friction's own time constant (the "
          "pairs' solreffriction, critically damped); 0 leaves friction on the contact's "
          "reference", low=0.0, high=10.0),
     Spec("mujoco.impratio", "1", "MuJoCo engine: frictional to normal constraint "
          "impedance (impratio; > 1 makes friction harder)", low=0.01, high=1000.0)),
    {"mujoco.elliptic": _assumed(1.0, "MuJoCo's elliptic cone: Coulomb's circular cone "
                                      "(Bullet's friction is two axes)"),
     "mujoco.fast_friction": _assumed(0.0, "MuJoCo's own friction reference (see "
                                           "docs/engines.md for what it does in an impact)"),
     "mujoco.friction_ms": _assumed(0.0, "friction on the contact's own reference "
                                         "(docs/engines.md: what a friction time constant "
                                         "does in an impact)"),
     "mujoco.impratio": _assumed(10.0, "friction nearly as hard as the normal constraint "
                                       "(MuJoCo recommends > 1 with elliptic cones)")},
    folded={"mujoco.contact_ms": CONTACT_MS})
