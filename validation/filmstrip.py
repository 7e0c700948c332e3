"""A filmstrip of a trial, like the paper's Fig. 7 and Fig. 10: frames from the film
cameras in a row each -- from the front, and from above (where a cylinder's turn shows) --
labelled with their time relative to the knock or the strikes."""

from __future__ import annotations

from pathlib import Path

import numpy as np


VIEWS = ("front", "from above")


def save_filmstrip(frames, path: str | Path, title: str = "") -> Path:
    """Write ``frames`` -- (time [s] from the knock, image or tuple of images, one per
    view) pairs -- to ``path`` (format from the extension), atomically: a row per view."""
    from matplotlib.figure import Figure

    from catchplan.plots import save

    n = len(frames)
    if n == 0:
        raise ValueError("no frames to draw")
    views = [img if isinstance(img, tuple) else (img,) for _, img in frames]
    rows = len(views[0])
    fig = Figure(figsize=(1.9 * n, 2.0 * rows + 0.3))
    axes = fig.subplots(rows, n, squeeze=False)
    for k, (t, _) in enumerate(frames):
        for r in range(rows):
            ax = axes[r][k]
            ax.imshow(np.asarray(views[k][r]))
            ax.set_xticks([])
            ax.set_yticks([])
            if k == 0 and rows > 1:
                ax.set_ylabel(VIEWS[r] if r < len(VIEWS) else "", fontsize=9)
        ms = round(t * 1e3)
        axes[0][k].set_title(f"{ms:+d} ms" if ms else "0 ms", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save(fig, path)
