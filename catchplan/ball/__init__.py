"""The ball target's analytic home (paper sec. III): impact models, the knock, eq 13.

* :mod:`.models` -- the :class:`~.models.BallImpactModel` contract and :data:`BALL_MODELS`
  (``coulomb``, ``paper``; ``routh``, ``stronge`` with the finger's own dynamics;
  ``compliant``, the knock over its contact time, in :mod:`.compliant`);
* :mod:`.forward` -- the forward model, eq 6-12 (:func:`knock`, :func:`alpha`);
* :mod:`.inverse` -- eq 13 (:func:`q1d`, :func:`q1d_cells`, :func:`q1d_many`, the reachable ranges);
* :mod:`.sensitivity` -- dq1d/dp by the implicit function rule, the q1 window;
* :mod:`.table` -- the design table's rows;
* :mod:`.scalar` -- a hand-written scalar U_alpha, an independent check of the derivation.

The names below are re-exported, so ``from catchplan import ball; ball.q1d(...)`` works.
"""

from .inverse import (GRID_STEP, Branch, Inverse, Unreachable, alpha_ranges, branches, brackets,
                      describe_ranges, q1d, q1d_cells, q1d_many, reachable_D, require_D, solve)
from .forward import TWO_PI, KnockState, alpha, knock, model_args, tip_state_models, wrap
from .models import (ARGS, BALL_MODELS, CONTACT_OUTPUTS, DEFAULT_BALL_MODEL, GENERATED_ARGS,
                     OUTPUTS, BallImpactModel, GeneratedBallModel, MobilityBallModel,
                     TipStateModel)
from . import compliant  # noqa: F401  (registers the compliant model)

__all__ = [
    "ARGS", "BALL_MODELS", "CONTACT_OUTPUTS", "DEFAULT_BALL_MODEL", "GENERATED_ARGS",
    "GRID_STEP", "OUTPUTS",
    "TWO_PI", "BallImpactModel", "Branch", "GeneratedBallModel", "Inverse", "KnockState",
    "MobilityBallModel", "TipStateModel", "Unreachable", "alpha", "alpha_ranges", "branches", "brackets",
    "describe_ranges", "knock", "model_args", "q1d", "q1d_cells", "q1d_many", "reachable_D", "require_D",
    "solve", "tip_state_models", "wrap",
]
