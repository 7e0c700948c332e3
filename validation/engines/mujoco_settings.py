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
    friction_ratio: float
    impratio: float


def _assumed(value: float, note: str) -> tuple[float, Source]:
    return value, Source("assumed", note)


def _friction_ms(values: list[float]) -> float:
    """The one friction time constant [ms] of every pair that ``mujoco.friction_ratio`` and
    the two contact times give (NaN where the pairs' differ)."""
    ratio, ball, cylinder = values
    return 1e3 * ratio * ball if ratio == 0 or ball == cylinder else float("nan")


#: ``mujoco.contact_ms`` [ms] was every MuJoCo pair's contact time; now each pair's is its
#: target's (``contact.duration``, ``cylinder.duration``), and the steps follow the
#: shortest.
CONTACT_MS = Folded(("contact.duration", "cylinder.duration"), lambda d: 1e3 * min(d),
                    "each pair's own contact time")

#: ``mujoco.friction_ms`` [ms] was one friction time constant for every pair (0: none, the
#: contact's own reference); now each pair's is ``mujoco.friction_ratio`` times its contact
#: time. A record that holds 0 was written with friction on the contact's reference.
FRICTION_MS = Folded(("mujoco.friction_ratio", "contact.duration", "cylinder.duration"),
                     _friction_ms, "friction's time constant as a multiple of each pair's "
                     "contact time",
                     implies=lambda ms: {"mujoco.friction_ratio": 0.0} if ms == 0 else {})

SETTINGS = Settings(
    "mujoco", Mujoco,
    (Spec("mujoco.elliptic", "1", "MuJoCo engine: friction cone, 1 elliptic, 0 pyramidal",
          choices=(0.0, 1.0)),
     Spec("mujoco.fast_friction", "1", "MuJoCo engine: 1 gives friction a time constant "
          "of two steps (solreffriction) in place of mujoco.friction_ratio's",
          choices=(0.0, 1.0)),
     Spec("mujoco.friction_ratio", "1", "MuJoCo engine: friction's own time constant (the "
          "pairs' solreffriction, critically damped) as a multiple of each pair's contact "
          "time; 0 leaves friction on the contact's reference", low=0.0, high=10.0,
          legacy=0.0),
     Spec("mujoco.impratio", "1", "MuJoCo engine: frictional to normal constraint "
          "impedance (impratio; > 1 makes friction harder)", low=0.01, high=1000.0)),
    {"mujoco.elliptic": _assumed(1.0, "MuJoCo's elliptic cone: Coulomb's circular cone "
                                      "(Bullet's friction is two axes)"),
     "mujoco.fast_friction": _assumed(0.0, "friction at mujoco.friction_ratio's time "
                                           "constant (docs/engines.md: what two steps do "
                                           "in an impact)"),
     "mujoco.friction_ratio": (1.0, Source(
         "fitted", "the sliding-impact test: friction at the contact's own time gives "
                   "Coulomb's tangential impulse to 1.3 % for both pairs at 1 and 0.25 ms "
                   "contacts, where the contact's reference gives as little as 74 % of it "
                   "(docs/engines.md)")),
     "mujoco.impratio": _assumed(10.0, "friction nearly as hard as the normal constraint "
                                       "(MuJoCo recommends > 1 with elliptic cones)")},
    folded={"mujoco.contact_ms": CONTACT_MS, "mujoco.friction_ms": FRICTION_MS})
