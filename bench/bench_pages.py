"""What a fresh page costs: writing a new array of private memory (as the core's threads use)
against one in shared memory (as its worker processes use), in the same run.

    python bench/bench_pages.py [--mb 64] [--repeat 5]

Each repetition, in this process and in this order: a new private array written once (with
NumPy's transparent-huge-page hint off, as inside ``core.analyze``, so small pages), written
again (its pages now present); a new ``multiprocessing.shared_memory`` block written once,
and again; and a block made the way the core makes them (``core._runtime.shared.arena``).
Prints the milliseconds of each and microseconds a 4 KiB page, and the ratio of a fresh
shared page to a fresh private one. Every array a stage of the worker processes makes is a
fresh shared block, so this is what they pay beyond the threads' way (at 256³ the opening's
passes and centres make about 224 MB of them).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def timed(fn, *args) -> float:
    t = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t


def one_repetition(nbytes: int) -> dict:
    from multiprocessing import shared_memory

    from core._runtime import shared

    out = {}
    a = np.empty(nbytes, np.uint8)
    out["private_first"] = timed(a.fill, 1)
    out["private_again"] = timed(a.fill, 2)
    del a
    shm = shared_memory.SharedMemory(create=True, size=nbytes)
    try:
        b = np.ndarray(nbytes, np.uint8, buffer=shm.buf)
        out["shared_first"] = timed(b.fill, 1)
        out["shared_again"] = timed(b.fill, 2)
        del b
    finally:
        shm.close()
        shm.unlink()
    with shared.arena(True) as new:
        c = new((nbytes,), np.uint8)
        out["arena_first"] = timed(c.fill, 1)
        del c
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mb", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args(argv)
    from core.budget import small_pages

    nbytes = a.mb << 20
    pages = nbytes / 4096
    print(f"load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores, {a.mb} MB arrays")
    ratios = []
    with small_pages():
        for _ in range(a.repeat):
            r = one_repetition(nbytes)
            ratios.append(r["shared_first"] / r["private_first"])
            print("  ".join(f"{k} {v * 1e3:6.1f} ms ({v / pages * 1e6:4.2f} us/page)" for k, v in r.items()))
    print(f"a fresh shared page / a fresh private page: {', '.join(f'{x:.1f}x' for x in ratios)}; "
          f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
