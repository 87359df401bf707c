"""How large a NumPy call must be for two Python threads to beat one (the GIL is handed over
at every call): the thresholds core.analysis.opening._MIN_LINES and core.analysis.distance._MIN_PLANE.

    python bench/bench_gil.py [--sizes 32768 65536 131072 262144 524288] [--repeat 3]

Each size: the same number of int16 add + maximum calls, on one thread, then split over
two threads; prints microseconds per call and the speed-up of each repetition.
"""

from __future__ import annotations

import argparse
import os
import threading
import time

import numpy as np


def work(calls: int, size: int) -> None:
    x = np.ones(size, np.int16)
    y = x.copy()
    z = x.copy()
    for _ in range(calls):
        np.add(x, y, out=z)
        np.maximum(z, x, out=x)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[32768, 65536, 131072, 262144, 524288])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores")
    for size in a.sizes:
        calls = max(10, int(2e8 / size))
        ups = []
        for _ in range(a.repeat):
            t = time.perf_counter()
            work(2 * calls, size)
            one = time.perf_counter() - t
            pair = [threading.Thread(target=work, args=(calls, size)) for _ in range(2)]
            t = time.perf_counter()
            for th in pair:
                th.start()
            for th in pair:
                th.join()
            ups.append(one / (time.perf_counter() - t))
        print(f"{size:>8} elements, {one / (4 * calls) * 1e6:6.1f} us a call: 2 threads "
              + " ".join(f"{u:.2f}x" for u in ups))
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
