"""A filmstrip of a trial, like the paper's Fig. 7 and Fig. 10: frames from the third
camera in a row, each labelled with its time relative to the knock."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def save_filmstrip(frames, path: str | Path, title: str = "") -> Path:
    """Write ``frames`` -- (time [s] from the knock, RGB image) pairs -- to ``path``
    (format from the extension), atomically."""
    from matplotlib.figure import Figure

    from catchplan.plots import save

    n = len(frames)
    if n == 0:
        raise ValueError("no frames to draw")
    fig = Figure(figsize=(1.9 * n, 2.3))
    axes = fig.subplots(1, n, squeeze=False)
    for ax, (t, img) in zip(axes[0], frames):
        ax.imshow(np.asarray(img))
        ms = round(t * 1e3)
        ax.set_title(f"{ms:+d} ms" if ms else "0 ms", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save(fig, path)
