"""Numeric modules generated from the sympy derivations; see catchplan.derive.codegen."""

from __future__ import annotations


def rendered(name: str) -> dict | None:
    """A JSON document rendered at code generation (``derive_report.json``,
    ``export_c.json``: proved fresh by tests), or None where it is missing or unreadable,
    so that the caller renders it anew."""
    import json
    from importlib import resources

    try:
        return json.loads(resources.files(__name__).joinpath(name).read_text("utf-8"))
    except (FileNotFoundError, ValueError):
        return None
