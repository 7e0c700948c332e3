r"""The figures' house style: one palette, one type size, math symbols, set-up in a footer.

* :data:`PALETTE` -- Okabe and Ito's colour-blind-safe colours, the colour cycle of every
  figure (``C0`` ... ``C7`` inside a styled function are these);
* :func:`styled` -- a figure function drawn under :data:`RC` (the cycle, the sizes);
* :func:`colour` -- the palette's i-th colour (what ``C{i}`` would be);
* :func:`footer` -- the set-up a figure holds for (the parameters, the engine), in small
  grey type under the axes, so that titles say what is shown and no more;
* :data:`SYMBOL` -- the quantities' names as math text (:math:`U_\alpha`, :math:`q_1`,
  :math:`\alpha_d`, :math:`\theta`, :math:`\omega`), for axis labels with their units.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar

#: Okabe & Ito (2008): blue, vermillion, bluish green, reddish purple, orange, sky blue,
#: black, yellow -- distinguishable in the common colour-vision deficiencies.
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000",
           "#F0E442")
#: A neutral grey for references (zero lines, bands, out-of-step marks).
GREY = "0.55"

#: The quantities as math text.
SYMBOL = {
    "U_alpha": r"$U_\alpha$", "q1": r"$q_1$", "q1d": r"$q_{1d}$", "q2": r"$q_2$",
    "alpha_d": r"$\alpha_d$", "theta": r"$\theta$", "omega": r"$\omega$", "D": r"$D$",
    "mu": r"$\mu$",
}

F = TypeVar("F", bound=Callable[..., Any])


def rc() -> dict[str, Any]:
    """The rc parameters of every figure."""
    from cycler import cycler

    return {"axes.prop_cycle": cycler(color=list(PALETTE)), "font.size": 8.0,
            "axes.titlesize": 9.0, "axes.labelsize": 8.5, "legend.fontsize": 7.0,
            "xtick.labelsize": 7.5, "ytick.labelsize": 7.5, "legend.frameon": False,
            "axes.grid": True, "grid.linewidth": 0.3, "grid.color": "0.85",
            "mathtext.fontset": "dejavusans"}


def styled(fn: F) -> F:
    """``fn`` (which returns a figure) drawn under the house style: colours and sizes are
    taken when each artist is made, so the figure keeps them once ``fn`` returns."""

    @functools.wraps(fn)
    def draw(*args: Any, **kwargs: Any) -> Any:
        import matplotlib

        with matplotlib.rc_context(rc()):  # type: ignore[arg-type]
            return fn(*args, **kwargs)

    return draw  # type: ignore[return-value]


def colour(i: int) -> str:
    """The ``i``-th colour of :data:`PALETTE` (repeating), as a hex string: matplotlib reads
    ``"C3"`` when it draws, after :func:`styled` has returned, so figures name colours by
    this instead."""
    return PALETTE[i % len(PALETTE)]


def footer(fig, text: str, width: int | None = None) -> None:
    """The figure's set-up, in small grey type under everything else (the layout leaves
    it its room); lines of at most ``width`` characters (default: the figure's width)."""
    import textwrap

    width = width or int(fig.get_figwidth() * 19)
    fig.supxlabel(textwrap.fill(text, width), fontsize=6.0, color="0.35")
