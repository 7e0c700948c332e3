"""The catchplan command line (installed as ``catchplan.cli``): click commands only.

Each command parses its options, calls the library and formats what it returns; no
physics lives here.
"""

from .app import cli, main

__all__ = ["cli", "main"]
