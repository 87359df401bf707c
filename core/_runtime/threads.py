"""Threads for the core's sweeps: NumPy releases the GIL inside its loops, so independent
slabs of a sweep run side by side on plain Python threads.

Every split used by the core is into pieces that do not read each other's output, so the
result is the same, bit for bit, for any thread count.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

# Below this many elements per slab the Python overhead of a thread outweighs the gain.
MIN_SLAB = 1 << 14


def cpu_count() -> int:
    """Cores this process may run on (the affinity mask where the system has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # macOS, Windows
        return max(1, os.cpu_count() or 1)


def resolve_threads(threads) -> int:
    """The thread count to use: ``None`` means every core; otherwise a whole number >= 1.

    Examples
    --------
    >>> resolve_threads(3)
    3
    >>> resolve_threads(None) >= 1
    True
    """
    if threads is None:
        return cpu_count()
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads must be a whole number of at least 1, or None for every core; got {threads!r}")
    return int(threads)


def slabs(n: int, threads: int, min_size: int = 1) -> list[slice]:
    """Split ``range(n)`` into at most ``threads`` contiguous slices of near-equal length,
    none shorter than ``min_size`` (unless there is only one).

    Examples
    --------
    >>> slabs(10, 3)
    [slice(0, 3, None), slice(3, 6, None), slice(6, 10, None)]
    >>> slabs(10, 3, min_size=6)
    [slice(0, 10, None)]
    """
    k = max(1, min(threads, n // max(1, min_size), n))
    cuts = [n * i // k for i in range(k + 1)]
    return [slice(cuts[i], cuts[i + 1]) for i in range(k)]


def run(tasks, threads: int) -> list:
    """Call each of ``tasks`` (callables without arguments); their results, in order.

    One task, or one thread, runs in the calling thread; otherwise a pool of at most
    ``threads`` threads runs them. An exception in a task is raised here.
    """
    tasks = list(tasks)
    if threads <= 1 or len(tasks) <= 1:
        return [t() for t in tasks]
    futures = [_pool(min(threads, len(tasks))).submit(t) for t in tasks]
    return [f.result() for f in futures]


_POOLS: dict = {}
_POOLS_LOCK = threading.Lock()


def _pool(workers: int) -> ThreadPoolExecutor:
    """One pool per worker count, kept for the life of the process: starting threads again
    for every sweep would cost time, and each new thread's heap would hold memory."""
    with _POOLS_LOCK:
        if workers not in _POOLS:
            _POOLS[workers] = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="openportals")
        return _POOLS[workers]


def copy_into(dst: np.ndarray, src: np.ndarray, threads: int) -> np.ndarray:
    """``dst[...] = src`` (same shape; either may be any view, a transpose say), by slabs
    of ``dst``'s outermost axis on threads.

    Where the outermost axes of ``dst`` and ``src`` differ (a transpose of a 3-D grid), the
    copy goes by tiles of :data:`TILE` along both, the third axis whole: a tile's reads and
    writes stay in cache, which makes a transposing copy 3-4 times faster than NumPy's own
    on a 256³ grid. The values copied are the same either way.
    """
    outer_d, outer_s = _outer_axis(dst), _outer_axis(src)
    n = dst.shape[outer_d] if dst.ndim else 1
    if dst.ndim != 3 or outer_d == outer_s:
        parts = slabs(n, threads, max(1, MIN_SLAB // max(1, dst.size // max(1, n))))
        at = [slice(None)] * dst.ndim
        tasks = []
        for s in parts:
            idx = tuple(at[:outer_d] + [s] + at[outer_d + 1:]) if dst.ndim else ()
            tasks.append(lambda idx=idx: np.copyto(dst[idx], src[idx], casting="unsafe"))
        run(tasks, threads)
        return dst
    blocks = [slice(i, i + TILE) for i in range(0, n, TILE)]
    parts = slabs(len(blocks), threads, max(1, MIN_SLAB // max(1, TILE * dst.size // n)))
    run([lambda s=s: _copy_tiles(dst, src, outer_d, outer_s, blocks[s]) for s in parts], threads)
    return dst


TILE = 16  # voxels a side of a tile of a transposing copy (measured best of 8-64 at 256³)


def _outer_axis(a: np.ndarray) -> int:
    """The axis of ``a`` with the largest stride (among axes longer than 1)."""
    if a.ndim == 0:
        return 0
    return max(range(a.ndim), key=lambda i: (a.shape[i] > 1, abs(a.strides[i]), -i))


def _copy_tiles(dst, src, axis_a: int, axis_b: int, rows) -> None:
    """Copy ``src`` into ``dst`` tile by tile: ``rows`` along ``axis_a``, tiles along ``axis_b``."""
    for ra in rows:
        for b in range(0, dst.shape[axis_b], TILE):
            idx = [slice(None)] * 3
            idx[axis_a], idx[axis_b] = ra, slice(b, b + TILE)
            idx = tuple(idx)
            np.copyto(dst[idx], src[idx], casting="unsafe")


def contiguous(src: np.ndarray, threads: int, dtype=None) -> np.ndarray:
    """A C-contiguous copy of ``src`` (of ``dtype`` if given), made by slabs on threads."""
    return copy_into(np.empty(src.shape, dtype or src.dtype), src, threads)
