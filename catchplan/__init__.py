"""catchplan: design and validate dynamic active catching with a high-speed hand.

Three rooms that depend one way: the analytic core (this package's own modules: numpy,
scipy, sympy, matplotlib), the PyBullet harness :mod:`catchplan.validation` (the only
place pybullet is imported) and the command line :mod:`catchplan.cli` (click only).
``docs/design.md`` in the repository describes the layout and its conventions.
"""

from . import _numerics

_numerics.pin()  # before numpy loads: the same records on any x86-64 CPU
_numerics.warn_if_unpinned()

__version__ = "0.1.0"
