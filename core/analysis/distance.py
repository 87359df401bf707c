"""D∞, the chessboard distance map (paper Definition 2)."""

from __future__ import annotations

import numpy as np

from .._runtime import shared, workers
from .._runtime.threads import contiguous, copy_into, resolve_threads, run
from ..voxels.grid import as_solid

# A group of half-sweeps works on its own copy of the map, so more groups cost memory:
# at most this many run at once (each holds 2 copies of the map, for the z transpose).
MAX_GROUPS = 3
# Groups run on threads only when the smallest plane has this many voxels: each NumPy call
# works on one plane, and below that handing the GIL between threads costs more than the
# call (see core.analysis.opening._MIN_LINES). The tests lower it.
_MIN_PLANE = 1 << 17


BORDERS = ("empty", "solid")


def check_border(border: str) -> str:
    if border not in BORDERS:
        raise ValueError(f"border must be one of {BORDERS}; got {border!r}")
    return border


def distance_dtype(shape) -> np.dtype:
    """Smallest unsigned dtype that holds any distance on this grid plus headroom for +1."""
    top = max(shape) + 2
    for dt in (np.uint8, np.uint16, np.uint32):
        if top <= np.iinfo(dt).max:
            return np.dtype(dt)
    raise ValueError(f"grid of shape {shape} is too large")


def chessboard_distance(solid, *, border: str = "empty", threads=1) -> np.ndarray:
    """Chessboard (26-) distance from every voxel to the nearest scene voxel.

    Parameters
    ----------
    solid : (nx, ny, nz) bool array
        True for scene voxels (S), False for empty space (E).
    border : {"empty", "solid"}
        ``"empty"``: nothing outside the grid is scene (the paper's convention); the grid
        must hold at least one scene voxel. ``"solid"``: the grid is wrapped in one layer of
        scene voxels, so a voxel is never farther than its distance to the grid's outside.
    threads : int or None
        Threads to sweep on (None: every core). The result is the same for any count.

    Returns
    -------
    distance : (nx, ny, nz) unsigned integer array
        ``D(x) = min_{y in S} max_i |x_i - y_i|``; 0 exactly on S.

    Notes
    -----
    Paper Definition 2. Exact. Computed by six plane sweeps, two per axis: a sweep along
    axis ``a`` relaxes each plane from the previous one through its 3x3 neighbourhood
    (``D[k] = min(D[k], min3x3(D[k-1]) + 1)``). Every nearest scene voxel ``y`` of ``x``
    has a dominant axis ``a`` with ``|x_a - y_a| = d(x, y)``, and the sweep along ``a``
    towards ``x`` follows a 26-path that advances one plane per step, so the minimum over
    the six sweeps is the exact distance. Each step is a handful of NumPy operations on
    one plane; nothing is quadratic in the distance.

    The six half-sweeps each find the distance to the scene voxels in one cone of
    directions, so they need not follow one another: with threads, groups of them run on
    copies of the initial map and the copies are combined by their minimum, which is the
    same exact distance.

    Examples
    --------
    >>> import numpy as np
    >>> s = np.zeros((5, 5, 1), bool); s[0, 0, 0] = True
    >>> chessboard_distance(s)[:, :, 0]
    array([[0, 1, 2, 3, 4],
           [1, 1, 2, 3, 4],
           [2, 2, 2, 3, 4],
           [3, 3, 3, 3, 4],
           [4, 4, 4, 4, 4]], dtype=uint8)
    """
    solid = as_solid(solid)
    border = check_border(border)
    if border == "empty" and not solid.any():
        raise ValueError(
            "the grid holds no scene voxel, so no distance is defined with border='empty'; "
            "use border='solid' to treat the outside of the grid as scene"
        )
    threads = resolve_threads(threads)
    if threads == 1:
        return _relax(_initial(solid, border))
    try:
        return _relax_parallel(_initial(solid, border), threads)
    except workers.WorkerError:  # a worker process ended (killed, out of memory): again, on threads
        return _relax_parallel(_initial(solid, border), threads, processes=False)


def _initial(solid: np.ndarray, border: str) -> np.ndarray:
    """0 on S, and on the border the distance to the grid's outside if that is scene; a
    distance larger than any elsewhere."""
    dt = distance_dtype(solid.shape)
    far = max(solid.shape)  # larger than any distance on the grid
    dist = np.full(solid.shape, far, dtype=dt)
    dist[solid] = 0
    if border == "solid":
        np.minimum(dist, _distance_to_outside(solid.shape, dt), out=dist)
    return dist


def _distance_to_outside(shape, dt) -> np.ndarray:
    """Chessboard distance to the layer of scene voxels just outside the grid."""
    out = None
    for axis, n in enumerate(shape):
        idx = np.arange(n)
        d = np.minimum(idx + 1, n - idx).astype(dt)
        d = d.reshape([n if a == axis else 1 for a in range(3)])
        out = d if out is None else np.minimum(out, d)
    return np.broadcast_to(out, shape)


def _relax(dist: np.ndarray) -> np.ndarray:
    """Six plane sweeps (forward and back along each axis), in place."""
    for axis in range(3):
        if dist.shape[axis] < 2:
            continue
        if axis == 2:
            # Planes across the last axis are strided badly; sweep a transposed copy.
            work = contiguous(np.moveaxis(dist, 2, 0), 1)
            _sweep_pair(work)
            copy_into(dist, np.moveaxis(work, 0, 2), 1)
        else:
            _sweep_pair(np.moveaxis(dist, axis, 0))
    return dist


def _relax_parallel(dist: np.ndarray, threads: int, processes: bool = True) -> np.ndarray:
    """The six half-sweeps in groups, each group on its own copy; their minimum. The groups
    run in worker processes (:mod:`core._runtime.workers`) where those can start, else on
    threads."""
    units = [(axis, step) for step in (1, -1) for axis in range(3) if dist.shape[axis] >= 2]
    groups = min(threads, MAX_GROUPS, len(units))
    procs = workers.pool(groups, 2 * dist.nbytes) if processes and dist.size >= workers.MIN_VOXELS else None
    if procs is not None:  # the first group here, the others in worker processes
        plan = _balanced(units, procs.size + 1)
        with shared.arena(True) as new:
            maps = [copy_into(new(dist.shape, dist.dtype), dist, threads) for _ in plan[1:]]
            procs.run(_half_sweeps_task, [(m, p) for m, p in zip(maps, plan[1:])],
                      local=lambda: _half_sweeps(dist, plan[0], _work(dist, plan[0])))
            for m in maps:
                np.minimum(dist, m, out=dist)
        return dist
    if dist.size // max(dist.shape) < _MIN_PLANE:
        groups = 1
    if groups <= 1:
        return _relax(dist)
    plan = [units[g::groups] for g in range(groups)]
    # Every large array is made here, in the calling thread: arrays that worker threads
    # allocate and free would stay in their own heaps and add to the peak.
    maps = [dist] + [dist.copy() for _ in plan[1:]]
    works = [_work(dist, p) for p in plan]
    run([lambda m=m, p=p, w=w: _half_sweeps(m, p, w) for m, p, w in zip(maps, plan, works)], threads)
    del works
    for m in maps[1:]:
        np.minimum(dist, m, out=dist)
    return dist


def _balanced(units, groups: int) -> list:
    """``units`` in ``groups`` groups of about equal cost, the two sweeps along an axis in one
    group: along z they share one transposed copy there and back, which costs about twice as
    much as both sweeps (measured at 256³), so a z pair weighs 3 and another pair 1."""
    pairs = [[u for u in units if u[0] == a] for a in (2, 0, 1)]  # the heaviest first
    plan, load = [[] for _ in range(groups)], [0] * groups
    for pair in (p for p in pairs if p):
        g = max(range(groups), key=lambda i: (-load[i], i))  # the least loaded, the last first
        plan[g] += pair
        load[g] += 3 if pair[0][0] == 2 else 1
    return [p for p in plan if p] or [[]]


def _work(dist: np.ndarray, units):
    """The z-first scratch copy that the sweeps ``units`` need, or None."""
    return np.empty(np.moveaxis(dist, 2, 0).shape, dist.dtype) if any(a == 2 for a, _ in units) else None


def _half_sweeps_task(dist: np.ndarray, units) -> None:
    """A worker process's group of :func:`_relax_parallel` (``dist`` in shared memory)."""
    _half_sweeps(dist, units, _work(dist, units))


def _half_sweeps(dist: np.ndarray, units, work) -> None:
    """Sweep ``dist`` in place along each ``(axis, step)`` of ``units``, in order; ``work``
    is an array of ``dist``'s shape with axis 2 first, for the sweeps along axis 2 (those
    next to each other in ``units`` share one copy there and back)."""
    a = np.empty(max(dist.shape) ** 2, dist.dtype)
    b = np.empty_like(a)
    for i, (axis, step) in enumerate(units):
        if axis == 2:
            if i == 0 or units[i - 1][0] != 2:
                copy_into(work, np.moveaxis(dist, 2, 0), 1)
            _sweep(work, step, a, b)
            if i == len(units) - 1 or units[i + 1][0] != 2:
                copy_into(np.moveaxis(dist, 2, 0), work, 1)
        else:
            _sweep(np.moveaxis(dist, axis, 0), step, a, b)


def _sweep(v: np.ndarray, step: int, a: np.ndarray, b: np.ndarray) -> None:
    """One sweep of ``v`` along its first axis (forward for ``step`` 1), in place;
    ``a`` and ``b`` are scratch of at least one plane."""
    n = v.shape[0]
    size = v[0].size
    a = a[:size].reshape(v.shape[1:])
    b = b[:size].reshape(v.shape[1:])
    for k in (range(1, n) if step == 1 else range(n - 2, -1, -1)):
        _min3x3(v[k - step], a, b)
        b += 1
        np.minimum(v[k], b, out=v[k])


def _sweep_pair(v: np.ndarray) -> None:
    """Forward then backward sweep of ``v`` along its first axis, in place."""
    n = v.shape[0]
    a = np.empty(v.shape[1:], v.dtype)
    b = np.empty(v.shape[1:], v.dtype)
    for order in (range(1, n), range(n - 2, -1, -1)):
        step = 1 if order.step == 1 else -1
        for k in order:
            prev = v[k - step]
            _min3x3(prev, a, b)
            b += 1
            np.minimum(v[k], b, out=v[k])


def _min3x3(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
    """b <- minimum of p over each 3x3 neighbourhood (clipped at the plane's edges)."""
    _min3(p, a, 0)
    _min3(a, b, 1)


def _min3(p: np.ndarray, out: np.ndarray, axis: int) -> None:
    """out <- minimum of p over each 3-neighbourhood along ``axis`` (0 or 1 of a plane)."""
    if p.shape[axis] == 1:
        np.copyto(out, p)
        return
    q = p if axis == 0 else p.T
    o = out if axis == 0 else out.T
    np.minimum(q[:-2], q[1:-1], out=o[1:-1])
    np.minimum(o[1:-1], q[2:], out=o[1:-1])
    np.minimum(q[0], q[1], out=o[0])
    np.minimum(q[-1], q[-2], out=o[-1])
