"""The opening forest's parents, from the source positions of the opening's three passes."""

from __future__ import annotations

import queue

import numpy as np

from .._runtime.threads import run, slabs

_SLAB = 1 << 18


def centres(src: dict, shape, threads: int = 1, new=np.empty, procs=None) -> np.ndarray:
    """Compose the per-pass source positions into the flat index of each voxel's parent.

    ``src[a]`` is in the layout of the pass along ``a`` (axis ``a`` first, the others in
    order): the voxel (c0, x1, x2) got its ball along y from (c0, c1, x2), which got it
    along z from (c0, c1, c2). Done by slabs of x planes (on threads, or with ``procs`` in
    worker processes, ``src`` and the arrays ``new`` makes then in shared memory), which
    only read ``src``, so the slabs do not depend on each other and the temporaries stay
    small.

    A root (Ω(x) = D(x)) needs no case of its own: no ball larger than D(x) covers x along
    any axis (it would make Ω(x) larger), so every pass finds x's own ball the largest, and
    nearest at distance 0; a scene voxel, which no ball covers, keeps its own radius 0 the
    same way. So the composition gives every root, and S, itself as parent (the tests check
    it against the oracle).
    """
    n0, n1, n2 = shape
    idx = np.int32 if n0 * n1 * n2 < 2**31 else np.int64
    forest = new(shape, idx)
    if not forest.size:
        return forest
    if procs is not None:
        parts = slabs(n0, procs.size + 1)
        procs.run(_centres_range, [(src[0], src[1], src[2], forest, s.start, s.stop) for s in parts[1:]],
                  local=lambda: _centres_range(src[0], src[1], src[2], forest, parts[0].start, parts[0].stop))
        return forest
    # Slabs of about _SLAB voxels: small temporaries, and all of them made here, in the
    # calling thread, one set per worker (a worker thread's heap would keep what it frees).
    per = max(1, min(n0, _SLAB // (n1 * n2)))
    parts = [slice(a, min(a + per, n0)) for a in range(0, n0, per)]
    spare = queue.SimpleQueue()
    for _ in range(min(threads, len(parts))):
        spare.put(_buffers(per * n1 * n2))
    flat = [src[a].reshape(-1) for a in (0, 1, 2)]
    offsets = _offsets(shape, idx)

    def task(s):
        scratch = spare.get()
        _centres_slab(flat, forest, s, offsets, scratch)
        spare.put(scratch)

    run([lambda s=s: task(s) for s in parts], threads)
    return forest


def _buffers(size: int):
    return np.empty(size, np.uint16), np.empty(size, np.uint16)


def _offsets(shape, idx):
    n0, n1, n2 = shape
    return (np.arange(n1, dtype=idx).reshape(n1, 1) * (n0 * n2) + np.arange(n2, dtype=idx),
            np.arange(n2, dtype=idx) * (n0 * n1))


def _centres_range(src0, src1, src2, forest, lo: int, hi: int) -> None:
    """:func:`_centres_slab` on the x planes ``lo:hi``, by slabs of about :data:`_SLAB` voxels
    (a worker process's share, or the caller's)."""
    n0, n1, n2 = forest.shape
    per = max(1, min(n0, _SLAB // (n1 * n2)))
    scratch = _buffers(per * n1 * n2)
    flat = [a.reshape(-1) for a in (src0, src1, src2)]
    offsets = _offsets(forest.shape, forest.dtype)
    for a in range(lo, hi, per):
        _centres_slab(flat, forest, slice(a, min(a + per, hi)), offsets, scratch)


def _centres_slab(flat, forest, s: slice, offsets, scratch) -> None:
    """:func:`centres` on the x planes ``s``; ``scratch`` holds a slab's temporaries."""
    n0, n1, n2 = forest.shape
    m = (s.stop - s.start) * n1 * n2
    shape = (s.stop - s.start, n1, n2)
    c1, c2 = (a[:m].reshape(shape) for a in scratch)
    out = forest[s]
    c0 = flat[0].reshape(forest.shape)[s]  # natural layout (the pass along x had x first)
    # c1 = src1[x1, c0, x2]
    np.multiply(c0, n2, out=out, dtype=out.dtype, casting="unsafe")
    out += offsets[0]
    np.take(flat[1], out, out=c1, mode="clip")
    # c2 = src2[x2, c0, c1]
    np.multiply(c0, n1, out=out, dtype=out.dtype, casting="unsafe")
    out += c1
    out += offsets[1]
    np.take(flat[2], out, out=c2, mode="clip")
    # flat index (c0 * n1 + c1) * n2 + c2
    np.multiply(c0, n1, out=out, dtype=out.dtype, casting="unsafe")
    out += c1
    out *= n2
    out += c2
