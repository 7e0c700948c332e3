"""Symbolic derivations (sympy) of the paper's equations from their premises.

Importing this package imports sympy; the numeric library never does. The compiled forms
live in :mod:`catchplan._generated`, written by :mod:`catchplan.derive.codegen`.
"""
