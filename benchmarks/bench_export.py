"""Time per call of the exported C `catchplan_q1d` (target: <= 2 us) against the Python
`catchplan.ball.q1d` for the same (alpha_d, D) and model, measured in one run; both on
cases a controller meets (reachable, near the table's D and alpha_d) and on unreachable
ones. The model is the default (`routh`) unless named.

    python benchmarks/bench_export.py [MODEL]
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan import ball, params
from catchplan.outputs import export
from catchplan.ball import inverse

import numpy as np  # noqa: E402  (after catchplan)

BENCH = r"""
#include <stdio.h>
#include <time.h>
#include "catchplan.h"
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t);
                          return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char **argv) {
    int n = 0; double a[4096], d[4096];
    while (n < 4096 && scanf("%lf %lf", &a[n], &d[n]) == 2) n++;
    int reps = argc > 1 ? atoi(argv[1]) : 50;
    double sink = 0.0, q; int ok = 0;
    double t0 = now();
    for (int r = 0; r < reps; ++r)
        for (int i = 0; i < n; ++i) { ok += catchplan_q1d(a[i], d[i], &q) == 0; sink += q; }
    double t1 = now();
    printf("%.6g %d %g\n", (t1 - t0) / ((double)reps * n), ok, sink);
    return 0;
}
"""


def c_time(exe: Path, cases, reps: int) -> float:
    text = "\n".join(f"{a!r} {d!r}" for a, d in cases) + "\n"
    r = subprocess.run([str(exe), str(reps)], input=text, capture_output=True, text=True,
                       check=True)
    return float(r.stdout.split()[0])


def main() -> int:
    cc = shutil.which("cc")
    if cc is None:
        print("no C compiler (cc)")
        return 1
    model = sys.argv[1] if len(sys.argv) > 1 else export.DEFAULT_EXPORT_MODEL
    p = params.load()
    rng = np.random.default_rng(1)
    Ds = rng.uniform(0.02, 0.08, 500)
    alphas = np.radians(rng.uniform(-20.0, 20.0, 500))
    reach = [(float(a), float(d)) for a, d in zip(alphas, Ds)
             if ball.q1d(float(a), float(d), p, model).reachable][:300]
    far = [(float(np.radians(-85.0)), float(d)) for d in np.linspace(0.02, 0.08, 50)]
    # 1 deg past the reachable range's lower end: inside the table's bounds, the full scan
    edge = [(float(inverse.alpha_ranges(float(d), p, model)[0][0] - np.radians(1.0)),
             float(d)) for d in np.linspace(0.02, 0.08, 20)]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "catchplan.h").write_text(export.c_header(p, model, "bench"))
        (tmp / "bench.c").write_text("#include <stdlib.h>\n" + BENCH)
        exe = tmp / "bench"
        subprocess.run([cc, "-std=gnu99", "-O2", "-o", str(exe), str(tmp / "bench.c"), "-lm"],
                       check=True)
        t_c = c_time(exe, reach, 200)
        t_c_far = c_time(exe, far, 200)
        t_c_edge = c_time(exe, edge, 5)
    t0 = time.perf_counter()
    for a, d in reach[:100]:
        ball.q1d(a, d, p, model)
    t_py = (time.perf_counter() - t0) / 100
    print(f"model {model}, preset {p.preset}")
    print(f"reachable cases ({len(reach)}): C {t_c * 1e6:.2f} us per call (target <= 2 us), "
          f"Python {t_py * 1e3:.2f} ms per call; Python / C = {t_py / t_c:.0f}x")
    print(f"unreachable cases ({len(far)}, alpha_d -85 deg): C {t_c_far * 1e6:.2f} us per call "
          f"(the table's bounds settle them)")
    print(f"unreachable by 1 deg ({len(edge)}): C {t_c_edge * 1e6:.0f} us per call (inside the "
          f"bounds: the full scan)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
