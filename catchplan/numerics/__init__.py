"""Numerics shared by the targets' models and nothing specific to any of them.

* :mod:`.small` -- small dense problems in Python floats (linear systems, quartic roots);
* :mod:`.brentq` -- Brent's method, step for step as scipy's, without importing it;
* :mod:`.kelvin_voigt` -- the no-pull contact's damping ratio for a restitution.

The pin of OpenBLAS's and numpy's kernels, which must run before numpy loads, stays in
:mod:`catchplan._numerics`.
"""
