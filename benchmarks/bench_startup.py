"""Start-up cost of `catchplan table --D 4` against `python -c "import numpy, scipy.optimize"`.

Nothing derives or lambdifies at start-up, so the ratio should stay small (aim <= 3x).
Each command runs 7 times; the medians are compared.
"""

import statistics
import subprocess
import sys
import time
from pathlib import Path

EXE = Path(sys.executable).with_name("catchplan")


def median_time(cmd, n=7):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main():
    base = median_time([sys.executable, "-c", "import numpy, scipy.optimize"])
    table = median_time([str(EXE), "table", "--D", "4"])
    print(f"python -c 'import numpy, scipy.optimize': {base * 1000:.0f} ms")
    print(f"catchplan table --D 4:                    {table * 1000:.0f} ms")
    print(f"ratio: {table / base:.2f} (aim <= 3)")
    return table / base


if __name__ == "__main__":
    main()
