"""A filmstrip of a trial, like the paper's Fig. 7 and Fig. 10: frames from the film
cameras in a row each -- from the front, and from above (where a cylinder's turn shows) --
every 10 ms from the planned contact, the fingers named on the first frame of each view,
the frame of the knock (or the strikes) framed in colour with its time, and the target's
own note on each frame (the ball's direction of flight, the cylinder's theta)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from catchplan.outputs.figstyle import colour, footer, styled

VIEWS = ("front", "from above")


def finger_marks(cameras, p, labels: Mapping[str, str]) -> list[dict[str, tuple]]:
    """Per camera, each finger's label (``labels``: finger -> label) at its pixel position:
    the finger's root joint (``p``'s hand) projected, set just below it."""
    from catchplan.cylinder.strike import base_point

    out = []
    for cam in cameras:
        marks = {}
        for finger, label in labels.items():
            u, v = cam.project(base_point(p, finger))
            marks[label] = (float(u), float(v) + 0.05 * cam.height)
        out.append(marks)
    return out


@styled
def _figure(frames, title: str, event, marks, caption: str):
    from matplotlib.figure import Figure

    n = len(frames)
    views = [img if isinstance(img, tuple) else (img,) for _, img, _ in frames]
    rows = len(views[0])
    fig = Figure(figsize=(1.75 * n, 1.85 * rows + 0.7), layout="constrained")
    axes = fig.subplots(rows, n, squeeze=False)
    at = _event_frame(frames, event)
    for k, (t, _, note) in enumerate(frames):
        for r in range(rows):
            ax = axes[r][k]
            ax.imshow(np.asarray(views[k][r]))
            ax.set_xticks([])
            ax.set_yticks([])
            ax.grid(False)
            if k == 0 and rows > 1:
                ax.set_ylabel(VIEWS[r] if r < len(VIEWS) else "")
            if k == 0 and r < len(marks):
                _label_fingers(ax, marks[r])
            if k == at:
                for side in ax.spines.values():
                    side.set_edgecolor(colour(1))
                    side.set_linewidth(2.5)
        ms = 10 * round(t * 100)  # frames are due on the 10 ms grid, within half a tick
        head = f"{ms:+d} ms" if ms else "0 ms"
        if k == at:
            head += f"\n{event[0]} at {event[1] * 1e3:+.1f} ms"
        axes[0][k].set_title(head, fontsize=8, color=colour(1) if k == at else "k")
        if note:
            axes[-1][k].set_xlabel(note, fontsize=8)
    if title:
        fig.suptitle(title)
    footer(fig, caption)
    return fig


def _event_frame(frames, event) -> int | None:
    """The index of the frame nearest the event."""
    if event is None or not math.isfinite(event[1]):
        return None
    return min(range(len(frames)), key=lambda k: abs(frames[k][0] - event[1]))


def _label_fingers(ax, marks: Mapping[str, tuple]) -> None:
    for label, (u, v) in marks.items():
        ax.annotate(label, (u, v), ha="center", va="top", fontsize=6.5, color="k",
                    bbox=dict(boxstyle="round,pad=0.15", fc="w", ec="none", alpha=0.8),
                    annotation_clip=True)


def save_filmstrip(frames, path: str | Path, title: str = "", event=None, marks=(),
                   caption: str = "") -> Path:
    """Write ``frames`` -- (time [s] from the planned contact, image or tuple of images, one
    per view, the target's note) -- to ``path`` (format from the extension), atomically: a
    row per view. ``event``: (what, its time [s] on the same clock), framed; ``marks``:
    per view the finger labels' pixel positions (:func:`finger_marks`)."""
    from catchplan.outputs.plots import save

    if len(frames) == 0:
        raise ValueError("no frames to draw")
    frames = [f if len(f) == 3 else (f[0], f[1], "") for f in frames]
    return save(_figure(frames, title, event, list(marks), caption), path)
