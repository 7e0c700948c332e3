"""The commands users wait for, against `python -c "import numpy, scipy.optimize"`, measured
in the same run (the targets beside each), and one cylinder strike plan in process.

Each command runs 3 times (1 with ``--quick``), each run after one of the import floor's
(``bench_startup.paired``: the machine's drift moves both alike); the medians are compared,
and each row prints its own floor.
"""

import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

from bench_startup import paired  # run from the repository root: benchmarks/ is on the path

EXE = str(Path(sys.executable).with_name("catchplan"))

#: (what, command, aim as a ratio to the import floor or None)
COMMANDS = [
    ("table --D 4", [EXE, "table", "--D", "4"], 3.0),
    ("table --target cylinder --theta 0:60:10",
     [EXE, "table", "--target", "cylinder", "--theta", "0:60:10"], 2.0),
    ("plot omega-theta", [EXE, "plot", "omega-theta", "-o", "{tmp}/ot.png"], 4.0),
    ("plot q1d-D --model paper,coulomb", [EXE, "plot", "q1d-D", "--model", "paper,coulomb",
                                          "-o", "{tmp}/q.png"], 3.0),
    ("plot q1d-D (every model)", [EXE, "plot", "q1d-D", "-o", "{tmp}/q.png"], 3.0),
    ("derive", [EXE, "derive"], 3.0),
]


def strike_plan_ms(n=15) -> tuple[float, float]:
    """One analytic strike plan (theta = 50 deg, default model), its caches cleared each
    time: the fastest and the median of ``n`` [ms]. The fastest is the plan's own cost
    (timeit's advice); the median says how much the machine added while it ran."""
    from catchplan.cylinder import contact, strategy
    from catchplan.params import load

    p = load()
    strategy.plan(math.radians(50.0), p)  # imports and first-call costs out of the timing
    ts = []
    for _ in range(n):
        contact.clear_caches()
        t0 = time.perf_counter()
        strategy.plan(math.radians(50.0), p)
        ts.append(time.perf_counter() - t0)
    return min(ts) * 1000, statistics.median(ts) * 1000


def main(argv=()):
    n = 1 if "--quick" in argv else 3
    with tempfile.TemporaryDirectory() as tmp:
        print(f"{'command':42s} {'ms':>7s} {'floor':>6s} {'ratio':>6s} {'aim':>5s}")
        for what, cmd, aim in COMMANDS:
            t, base = paired([c.format(tmp=tmp) for c in cmd], n)
            goal = "" if aim is None else "<= " + format(aim, "g")
            print(f"{what:42s} {t * 1000:7.0f} {base * 1000:6.0f} {t / base:6.2f} {goal:>5s}")
    fastest, median = strike_plan_ms()
    print(f"one cylinder strike plan (theta 50 deg, in process): fastest {fastest:.1f} ms, "
          f"median {median:.1f} ms of 15 (aim <= 5)")


if __name__ == "__main__":
    main(sys.argv[1:])
