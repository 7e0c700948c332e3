"""Draw ``experiments/free_base.py``'s documents: the striker's base joint R_base during
the hold test, free (the bug put back) and servoed (the code as it is), in both engines.

Usage, from the repository root with the project installed::

    python experiments/free_base_plot.py figures/free-base-mujoco.json \\
        figures/free-base-pybullet.json -o figures/free-base.png
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan.outputs.figstyle import colour, rc
from catchplan.validation import judge

import matplotlib  # noqa: E402  (after catchplan)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

#: The variants drawn, with their colour and label.
STYLE = {"free": (colour(1), "R_base free (the bug put back)"),
         "servoed": (colour(0), "R_base servoed (the code): under 0.001°, drawn at it")}
#: How each engine is named in a title.
NAMES = {"mujoco": "MuJoCo", "pybullet": "pybullet"}
#: |R_base| below this [deg] is drawn at it (a log axis has no zero).
FLOOR = 1e-3


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("docs", nargs="+", type=Path)
    ap.add_argument("-o", "--out", type=Path, required=True)
    a = ap.parse_args(argv)
    plt.rcParams.update(rc())
    fig, axes = plt.subplots(1, len(a.docs), figsize=(5.2 * len(a.docs), 4.0), sharey=True,
                             squeeze=False, layout="constrained")
    turn, hold = judge.HOLD_TURN * 1e3, judge.HOLD_TIME * 1e3
    for ax, path in zip(axes[0], a.docs):
        doc = json.loads(path.read_text())
        engine = NAMES.get(path.stem.removeprefix("free-base-"), path.stem)
        for v, (col, label) in STYLE.items():
            for k, t in enumerate(doc["trials"]):
                ys = [max(abs(y), FLOOR) for y in t[v]["R_base_deg_every_25ms"]]
                ax.plot([25 * i for i in range(len(ys))], ys, color=col, alpha=0.45, lw=1,
                        label=f"{label}, {len(doc['trials'])} balls" if k == 0 else None)
        for start, name in ((turn, "on its side"), (2 * turn + hold, "upside down")):
            ax.axvspan(start, start + hold, color="0.9", zorder=0)
            ax.text(start + hold / 2, 150, name, ha="center", va="top", fontsize=8)
        ax.set_yscale("log")
        ax.set_ylim(FLOOR / 2, 200)
        ax.set_xlabel("time in the hold test [ms]")
        ax.set_title(f"{engine}: the first {len(doc['trials'])} rested balls")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("|R_base| [deg]")
    # below the panels: inside, it covers the servoed lines drawn at the floor
    fig.legend(*axes[0][0].get_legend_handles_labels(), loc="outside lower center", ncols=2)
    fig.suptitle("The striker's base joint while the hand turns (grey: the judged windows; "
                 "a line ends where its ball fell out)")
    fig.savefig(a.out, dpi=110, metadata={"Software": None})
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
