"""catchplan: design and validate dynamic active catching with a high-speed hand.

The analytic core lives here (numpy, scipy, sympy, matplotlib); the command line and the
PyBullet harness are the sub-packages ``catchplan.cli`` and ``catchplan.validation``,
which sit in the checkout's top-level ``cli/`` and ``validation/`` folders and are mapped
into this namespace on install.

Layout trap: when a checkout's root is on ``sys.path`` (``python -m pytest``, ``python -c``
from the root), this folder shadows the installed package and the mapped sub-packages
would not be found. The lines below add the checkout root to this package's search path in
that case only, so ``catchplan.cli`` resolves to ``<root>/cli`` and both ways of importing
give the same modules (``tests/test_layout.py`` proves it).
"""

from pathlib import Path as _Path

__version__ = "0.1.0"

_root = _Path(__file__).resolve().parent.parent
if (_root / "cli" / "__init__.py").is_file() and not (_Path(__file__).parent / "cli").exists():
    __path__.append(str(_root))  # noqa: F821  (a package's __path__)
del _Path, _root
