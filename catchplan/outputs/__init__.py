"""What catchplan makes from the targets' models: the layer above :mod:`catchplan.ball` and
:mod:`catchplan.cylinder`.

* :mod:`.export` -- the design as a header-only C99 file (``catchplan export``);
* :mod:`.fit` -- parameters fitted to measured knocks (``catchplan fit``);
* :mod:`.plots` -- the figures, drawing data the targets' ``curves`` modules and the records
  give (``catchplan plot``);
* :mod:`.figstyle` -- the figures' one house style.

Nothing under it is imported by the targets or by the layer beneath them.
"""
