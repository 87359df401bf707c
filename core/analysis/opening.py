"""Ω∞, the opening map (paper Definition 4), and an opening forest Ωf (Definition 7)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._runtime import shared, workers
from .._runtime.threads import contiguous, copy_into, resolve_threads, run, slabs
from .centres import centres

# Lines per thread at least. Each NumPy call of a sweep works on one plane of a slab; below
# about 2**17 elements it lasts a few microseconds, and handing the GIL between threads
# costs more than that (measured: 2 threads slower than 1 on 65,536-element calls, about
# 1.7x faster on 524,288). So a 256³ grid (65,536 lines) runs its passes on one thread and
# a 512³ grid on two. The tests lower it to split even tiny grids.
_MIN_LINES = 1 << 17
_CACHE_LINES = 1 << 16  # lines swept together on one thread (see _dilate_slab)
_PROC_SCRATCH = 5  # bytes a voxel of the grid at most for a piece's scratch, in each process


@dataclass(frozen=True)
class OpeningForest:
    """The opening map and the opening forest of a distance map.

    Attributes
    ----------
    opening : (nx, ny, nz) unsigned integer array, voxels
        Ω∞(x): the radius of the largest maximal ball containing x; 0 on S.
    forest : (nx, ny, nz) int32 array (int64 for grids of 2**31 voxels or more)
        Flat C-order index of the parent Ωf(x). ``forest[x] == x`` for roots
        (Ω∞(x) = D∞(x)) and for scene voxels.
    processes : int
        Worker processes that swept beside this one (:mod:`core._runtime.workers`); 0 when
        the passes ran in this process only.
    """

    opening: np.ndarray
    forest: np.ndarray
    processes: int = 0


def opening_forest(distance: np.ndarray, *, threads=1) -> OpeningForest:
    """Opening map and opening forest of a chessboard distance map.

    Parameters
    ----------
    distance : (nx, ny, nz) unsigned integer array
        D∞ as returned by :func:`core.chessboard_distance` (0 on S).
    threads : int or None
        Threads (None: every core), each on a slab of lines; the same result for any count.

    Returns
    -------
    OpeningForest
        ``opening`` (Definition 4) and ``forest`` (Definition 7). When worker processes made
        it, ``forest`` lives in shared memory whose name is gone once this returns: an array
        like any other, freed with it, except that a forked child shares its pages instead
        of copying them on write.

    Notes
    -----
    The maximal ball of ``y`` is the cube ``B(y) = {x : d∞(x, y) < D(y)}`` and
    ``Ω(x) = max {D(y) : x ∈ B(y)}``. A cube is a product of intervals, so the maximum
    separates into three 1-D passes, as in the paper's Algorithm 1: after the pass along
    one axis every voxel holds the largest ball that covers it along that axis; a larger
    ball covers at least as far along the remaining axes, so keeping only the largest
    loses nothing.

    Each 1-D pass solves ``out[i] = max {r[j] : |i - j| < r[j]}``. The paper's Algorithm 2
    does this with a per-line deque; here the same maximum is found with plane sweeps of
    constant state, which vectorise over all lines at once. They rely on one property,
    proved in docs/method.md and checked by the tests: the input of every pass is
    1-Lipschitz along the swept axis (D is, and so is the result of a pass along the
    other axes). Then ball ends ``j + r[j]`` never decrease along a line, the balls
    alive at ``i`` are a contiguous run ``[lo(i), i]``, and the line splits into blocks,
    each starting where the previous block's first ball ends. Inside a block a running
    maximum is exact; the balls of the previous block that are still alive (and not
    dominated by a later ball of their block) are dropped where they die and spread back
    by a backward running maximum.

    The forest is fixed by the definition alone, independent of the scan order: the
    parent of a non-root ``x`` is, among the centres ``c`` of maximal balls of radius
    Ω(x) that contain ``x``, the nearest one: smallest ``|x0 - c0|``, then ``|x1 - c1|``,
    then ``|x2 - c2|``, each tie going to the larger coordinate. Roots (Ω = D) are their
    own parents. Each half-pass carries ``(radius, position)`` keys, so its maximum is the
    largest, then nearest, ball on that side; the two sides are merged by distance, and
    the centres are recovered through the three passes (z first, x last, so x decides
    first). This rule splits far fewer trees than others (see docs/method.md).

    Examples
    --------
    >>> import numpy as np
    >>> from core.analysis.distance import chessboard_distance
    >>> s = np.ones((7, 3, 1), bool); s[1:6, 1, 0] = False
    >>> s[3, 0, 0] = False  # a side niche of width 1
    >>> of = opening_forest(chessboard_distance(s))
    >>> of.opening[:, :, 0].T
    array([[0, 0, 0, 1, 0, 0, 0],
           [0, 1, 1, 1, 1, 1, 0],
           [0, 0, 0, 0, 0, 0, 0]], dtype=uint8)
    """
    dist = np.asarray(distance)
    if dist.ndim != 3:
        raise ValueError(f"distance must be 3-D; got shape {dist.shape}")
    if max(dist.shape) >= 2**15:
        raise ValueError(f"grid axis of {max(dist.shape)} voxels is longer than supported (32767)")
    threads = resolve_threads(threads)
    rmax = int(dist.max()) if dist.size else 0
    procs = workers.pool(threads, 8 * dist.size) if dist.size >= workers.MIN_VOXELS else None
    if procs is not None:
        try:
            return _opening_forest(dist, rmax, threads, procs)
        except workers.WorkerError:  # a worker ended (killed, out of memory): once more, on threads
            pass
    return _opening_forest(dist, rmax, threads, None)


def _opening_forest(dist, rmax: int, threads: int, procs) -> OpeningForest:
    """:func:`opening_forest` after its checks; with ``procs``, large grids on several
    cores sweep in worker processes, on arrays in shared memory."""
    # Pass along z on a copy with z first (planes contiguous); then along y on a view of the
    # grid in its own layout (each plane a stack of contiguous rows) and along x, both in place.
    shapes = [np.moveaxis(dist, a, 0).shape for a in (2, 1, 0)]
    with shared.arena(procs is not None) as new:
        scratch = _scratch(shapes, rmax, threads, procs)
        rad = copy_into(new(shapes[0], np.uint16), np.moveaxis(dist, 2, 0), threads)
        src = {2: _dilate_axis(rad, rmax, threads, scratch, new, procs)}
        rad = copy_into(new(dist.shape, np.uint16), np.moveaxis(rad, 0, 2), threads)
        src[1] = _dilate_axis(np.moveaxis(rad, 1, 0), rmax, threads, scratch, new, procs)
        src[0] = _dilate_axis(rad, rmax, threads, scratch, new, procs)
        del scratch
        if procs is not None:
            procs.run(workers.drop_scratch, [()] * procs.size)
        forest = centres(src, dist.shape, threads, new, procs)
        del src
        opening = contiguous(rad, threads, dist.dtype)
        del rad
    return OpeningForest(opening=opening, forest=forest, processes=procs.size if procs is not None else 0)


def _key_dtype(n: int, rmax: int):
    bits = max(1, (n - 1).bit_length())
    top = (rmax << bits) | ((1 << bits) - 1)
    return bits, (np.uint16 if top < 2**16 else np.uint32)


def _plan(shape, threads: int, procs=None, rmax: int = 0):
    """The slabs of rows (one per thread, or per worker process and the caller) and the rows
    of a piece of a pass over ``shape``. With processes, each has a piece's scratch of its own,
    so a piece is at most :data:`_PROC_SCRATCH` bytes a voxel of the grid (long lines would
    otherwise make pieces of hundreds of MB; a 256³ grid's pieces are whole slabs)."""
    n, rows, cols = shape
    lines = _CACHE_LINES
    if procs is not None:
        parts = slabs(rows, procs.size + 1)
        width = np.dtype(_key_dtype(n, rmax)[1]).itemsize
        # five buffers of ``width`` bytes for each voxel of a piece's lines of n voxels
        lines = min(lines, max(cols, int(_PROC_SCRATCH * rows * cols / (5 * width))))
    else:
        parts = slabs(rows, threads, max(1, _MIN_LINES // max(1, cols)))
    step = max(1, min(lines // max(1, cols), max(s.stop - s.start for s in parts)))
    return parts, step


def _scratch(shapes, rmax: int, threads: int, procs=None) -> list:
    """Byte buffers for the scratch of the passes over ``shapes``, one set of five per slab
    swept in this process.

    Made once for the three passes, here, in the calling thread: arrays that worker threads
    allocate and free would stay in their own heaps and add to the peak, and pages freed
    and asked for again between passes cost system time to fault in anew. Flat, so that
    every piece's arrays are C-contiguous; each buffer is as long as the widest (the masks
    use the first part only, and pages never touched take no memory).
    """
    need, sets = 1, 1
    for shape in shapes:
        parts, step = _plan(shape, threads, procs, rmax)
        need = max(need, _scratch_bytes(shape, step, rmax))
        sets = max(sets, 1 if procs is not None else len(parts))
    return [tuple(np.empty(need, np.uint8) for _ in range(5)) for _ in range(sets)]


def _scratch_bytes(shape, step: int, rmax: int) -> int:
    return shape[0] * step * shape[2] * np.dtype(_key_dtype(shape[0], rmax)[1]).itemsize


def _dilate_axis(rad: np.ndarray, rmax: int, threads: int = 1, scratch=None, new=np.empty,
                 procs=None) -> np.ndarray:
    """One separable pass along axis 0 of ``rad`` (uint16, (n, A, B), rows along B
    contiguous; it may be a view), in place.

    Writes over ``rad`` the radius of the largest ball covering each voxel along that axis,
    and returns the position along the axis of the voxel that holds it (uint16, a new
    C-contiguous array of ``rad``'s shape). A key ``(radius << bits) | position`` orders
    balls by radius, then by position. Each thread takes a slab of rows (axis 1).
    ``scratch``: buffers from :func:`_scratch` (made here if None). With ``procs`` (a
    :class:`core._runtime.workers.Pool`; ``rad`` and the arrays ``new`` makes then in
    shared memory) the workers take a slab each and this process the first.
    """
    bits, kdt = _key_dtype(rad.shape[0], rmax)
    out_src = new(rad.shape, np.uint16)
    parts, step = _plan(rad.shape, threads, procs, rmax)
    if scratch is None:
        scratch = _scratch([rad.shape], rmax, threads, procs)
    tasks = [lambda s=s, w=w: _dilate_slab(rad, bits, kdt, out_src, w, s, step) for s, w in zip(parts, scratch)]
    if procs is None:
        run(tasks, threads)
    else:
        procs.run(_dilate_task, [(rad, out_src, rmax, s.start, s.stop, step) for s in parts[1:]], local=tasks[0])
    return out_src


def _dilate_task(rad, out_src, rmax: int, lo: int, hi: int, step: int) -> None:
    """A worker process's slab of :func:`_dilate_axis`: the rows ``lo:hi``."""
    bits, kdt = _key_dtype(rad.shape[0], rmax)
    bufs = workers.scratch(_scratch_bytes(rad.shape, step, rmax), 5)
    _dilate_slab(rad, bits, kdt, out_src, bufs, slice(lo, hi), step)


def _dilate_slab(rad, bits, kdt, out_src, scratch, s: slice, step: int) -> None:
    """:func:`_dilate_lines` on the rows ``s``, by pieces of ``step`` rows (about
    :data:`_CACHE_LINES` lines): the arrays of one plane of a piece stay in the core's cache
    between the calls of a sweep (a 512³ plane of keys is 1 MB; 65,536 lines are 256 kB)."""
    for lo in range(s.start, s.stop, step):
        p = slice(lo, min(lo + step, s.stop))
        shape = (rad.shape[0], p.stop - p.start, rad.shape[2])
        size = shape[0] * shape[1] * shape[2]
        views = [a[:size * np.dtype(dt).itemsize].view(dt).reshape(shape)
                 for a, dt in zip(scratch, (kdt, kdt, bool, bool, kdt))]
        _dilate_lines(rad[:, p], bits, kdt, out_src[:, p], views)


def _dilate_lines(r, bits, kdt, out_src, scratch) -> None:
    """Both halves of the pass on the lines of ``r`` (along axis 0), the radii written over
    ``r``, the positions into ``out_src``; ``scratch`` is five C-contiguous arrays shaped like
    ``r``: forward keys, backward keys, two masks, late keys."""
    fwd, best, stays, outlive, late = scratch
    _half_pass(r, bits, kdt, scratch=(fwd, stays, outlive, late))
    # The other half is the same sweep on the reversed lines (a view), with positions
    # counted from the far end, so that there too the maximum picks the nearest of equal
    # balls. Its last sweep merges the two halves plane by plane, while they are in cache,
    # and writes plane i over r once r is no longer read.
    _half_pass(r[::-1], bits, kdt, merge=(fwd, r, out_src), scratch=(best, stays, outlive, late))


def _merge_plane(f, b, i, n, mask, bits, out_r, out_src, t):
    """Merge the forward key ``f`` and the backward key ``b`` of plane ``i`` (both are
    overwritten).

    Larger ball first; between equal balls the nearer centre; at equal distance the one
    further along the axis (the backward one). A forward centre ``jf <= i`` is at distance
    ``i - jf``, so ``f + (n-1-i)`` holds ``n-1-distance`` in its position bits, and so does
    ``b + i`` for the backward one: the larger of the two keys is the ball to take. (No
    masked or casting NumPy call here: those are many times slower than plain ones.)
    """
    take_b, m = t
    np.add(f, n - 1 - i, out=f)
    np.add(b, i, out=b)
    np.greater_equal(b, f, out=take_b)
    np.maximum(f, b, out=f)
    np.right_shift(f, bits, out=out_r, casting="unsafe")
    np.bitwise_and(f, mask, out=m, casting="unsafe")
    np.subtract(n - 1, m, out=m)  # the distance to the centre
    np.subtract(i, m, out=out_src)  # the forward centre (modulo 2**16 when the backward one wins)
    np.multiply(m, take_b.view(np.uint8), out=m)
    np.left_shift(m, 1, out=m)
    np.add(out_src, m, out=out_src)  # or the backward one, i + distance


def _half_pass(r: np.ndarray, bits: int, kdt, merge=None, scratch=None):
    """``out[i] = max {key[j] : j <= i < j + r[j]}`` along axis 0 of an (n, ...) array.

    ``key[j] = (r[j] << bits) | j`` (dtype ``kdt``) orders balls by radius, then by
    position. ``r`` (uint16, rows contiguous; it may be a reversed view) must be
    1-Lipschitz along axis 0. Returns a new array of keys; or, given ``merge =
    (forward, out_r, out_src)`` (this being the backward half, on reversed lines), merges
    each finished plane with the forward half into ``out_r`` and ``out_src``. ``scratch``
    = (keys, two masks, late keys), each C-contiguous and shaped like ``r``, is used
    instead of new arrays (the keys are the result).

    Block structure: a block opens at the first voxel not covered by the ball that
    opened the previous block, so every ball alive at ``i`` either lies in ``i``'s block
    (a running maximum since the block opened) or in the block before, which it
    outlives; those are collected where they die and spread back by a running maximum.
    Masks multiply as uint8 views (a bool operand would be cast first).
    """
    n, plane = r.shape[0], r.shape[1:]
    if scratch is None:
        scratch = (np.empty(r.shape, kdt), np.empty(r.shape, bool), np.empty(r.shape, bool), np.empty(r.shape, kdt))
    # stays: False where a block opens; outlive: the ball outlives its block and may matter after it
    best, stays, outlive, late = scratch
    block_end = np.zeros(plane, np.uint16)  # where the ball that opened the current block ends
    end = np.empty(plane, np.uint16)
    step = np.empty(plane, np.uint16)
    t = np.empty(plane, bool)
    for k in range(n):
        rk = r[k]
        np.add(rk, k, out=end)
        cont = stays[k]
        np.greater(block_end, k, out=cont)
        # A new block ends where its first ball ends (a scene voxel, end = k, is a block
        # of its own: the next voxel opens the next block): block_end = cont ? block_end : end,
        # as end + (block_end - end) * cont modulo 2**16.
        np.subtract(block_end, end, out=step)
        np.multiply(step, cont.view(np.uint8), out=step)
        np.add(end, step, out=block_end)
        key = late[k]  # the keys wait there for _drop_late_balls, which zeroes each plane
        _key(rk, bits, k, key)
        bk = best[k]
        if k:
            np.multiply(best[k - 1], cont.view(np.uint8), out=bk)
            np.maximum(bk, key, out=bk)
        else:
            np.copyto(bk, key)
        # A ball outlives its block when it ends after the next block opens (of balls with
        # the same end only the first, the largest, matters: see _drop_late_balls).
        o = outlive[k]
        np.greater(end, block_end, out=o)
        np.less(block_end, n, out=t)  # a next block exists on this line
        o &= t
    _drop_late_balls(r, bits, kdt, outlive, stays, late)
    # Backward running maximum of the late balls, restarting at each block start.
    run = np.zeros(plane, kdt)
    if merge is not None:
        fwd, out_r, out_src = merge
        tmp = (np.empty(plane, bool), np.empty(plane, np.uint16))
    for k in range(n - 1, -1, -1):
        np.maximum(run, late[k], out=run)
        np.maximum(best[k], run, out=best[k])
        if merge is not None:
            i = n - 1 - k
            _merge_plane(fwd[i], best[k], i, n, (1 << bits) - 1, bits, out_r[i], out_src[i], tmp)
        if k:
            np.multiply(run, stays[k].view(np.uint8), out=run)
    return None if merge is not None else best


def _key(rk, bits: int, k: int, out) -> None:
    """``out <- (rk << bits) | k`` (a cast only for 32-bit keys)."""
    if out.dtype == rk.dtype:
        np.left_shift(rk, bits, out=out)
    else:
        np.left_shift(rk, bits, out=out, dtype=out.dtype, casting="unsafe")
    out |= k


def _drop_late_balls(r, bits: int, kdt, outlive, stays, late) -> None:
    """Write into ``late`` each ball that outlives its block, where it dies.

    ``late`` holds the keys on entry (the forward sweep left them there); each plane is read
    and zeroed before any ball can die in it (balls die after their block). A ball marked in
    ``outlive`` matters after its block only if no later ball of its block is at least as
    large (that one lives longer); each ball that still outlives is dropped where it dies, in
    the next block. Of balls with the same end (consecutive) the first is the largest, and the
    sweep goes backwards, so it is written last. Balls that run off the line meet at its last
    voxel by their maximum; a ball that ends there exactly lies before them on its line, so it
    is written after them, and it outlives only if none of them is as large.
    """
    n = r.shape[0]
    flat = late.reshape(n, -1)  # a view: the scratch is C-contiguous
    t = np.empty(r.shape[1:], bool)
    run = np.zeros(r.shape[1:], kdt)
    for k in range(n - 1, -1, -1):
        kk = late[k]
        o = outlive[k]
        np.greater(kk, run, out=t)
        o &= t
        np.maximum(run, kk, out=run)
        np.multiply(run, stays[k].view(np.uint8), out=run)
        idx = np.flatnonzero(o)
        vals = kk.reshape(-1)[idx]
        kk.fill(0)
        if not idx.size:
            continue
        dies = (vals >> bits).astype(np.intp)
        dies += k - 1
        if dies.max() < n:  # distinct ends give distinct places: one flat put (the usual case)
            dies *= flat.shape[1]
            dies += idx
            np.put(late.reshape(-1), dies, vals)
            continue
        inside = dies < n
        flat[dies[inside], idx[inside]] = vals[inside]
        off = ~inside  # balls that run off the line die at its last voxel (in the next block)
        np.maximum.at(flat[n - 1], idx[off], vals[off])
