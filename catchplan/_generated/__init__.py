"""Numeric modules generated from the sympy derivations; see catchplan.derive.codegen."""
