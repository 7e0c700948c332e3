"""catchplan: design and validate dynamic active catching with a high-speed hand.

Three rooms that depend one way: the analytic core (this package's own modules: numpy,
scipy, sympy, matplotlib), the PyBullet harness :mod:`catchplan.validation` (the only
place pybullet is imported) and the command line :mod:`catchplan.cli` (click only).
``docs/design.md`` in the repository describes the layout and its conventions.
"""

__version__ = "0.1.0"


def pin_numerics() -> str:
    """Pin numpy's and OpenBLAS's kernels to the ones every x86-64 CPU runs.

    A seed then gives the committed records bit for bit on any machine
    (:mod:`catchplan._numerics`). Call it before numpy is imported (first thing in a
    script or notebook); importing catchplan does not do it.

    Returns
    -------
    str
        What the process runs: ``"pinned"``, or why not.

    Warns
    -----
    RuntimeWarning
        Once, where numpy was imported first (its kernels are chosen at import).
    """
    from . import _numerics

    got = _numerics.pin()
    _numerics.warn_if_unpinned()
    return got
