"""Named parameter sets (``NAME.toml``); see :func:`catchplan.params.load`."""
