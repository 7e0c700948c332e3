"""Start-up cost of `catchplan table --D 4` against `python -c "import numpy, scipy.optimize"`.

Nothing derives or lambdifies at start-up, so the ratio should stay small (aim <= 3x).
Each command runs 7 times, alternating with the floor; the medians are compared.
"""

import statistics
import subprocess
import sys
import time
from pathlib import Path

EXE = Path(sys.executable).with_name("catchplan")


def _once(cmd) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


#: The baseline every command is compared with.
FLOOR = [sys.executable, "-c", "import numpy, scipy.optimize"]


def paired(cmd, n=7, floor=FLOOR) -> tuple[float, float]:
    """The medians of ``cmd`` and of ``floor`` [s], run alternately ``n`` times each, so
    that the machine's drift during a benchmark (it moves by 1.5x within minutes on a
    shared machine) moves both alike."""
    pairs = [(_once(floor), _once(cmd)) for _ in range(n)]
    return statistics.median(c for _, c in pairs), statistics.median(f for f, _ in pairs)


def main():
    table, base = paired([str(EXE), "table", "--D", "4"])
    print(f"python -c 'import numpy, scipy.optimize': {base * 1000:.0f} ms")
    print(f"catchplan table --D 4:                    {table * 1000:.0f} ms")
    print(f"ratio: {table / base:.2f} (aim <= 3)")
    return table / base


if __name__ == "__main__":
    main()
