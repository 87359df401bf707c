"""Seeded random meshes and arguments for the fuzz tier (tests/core/test_fuzz.py).

:func:`case` turns ``(seed, index)`` into one call of ``core.voxelize`` (and, if it returns a
grid, ``core.analyze``): small meshes that are open, non-manifold, degenerate, with huge or tiny
coordinates, NaN or infinite corners, duplicate vertices, out-of-range or negative indices,
wrong shapes and dtypes, and bad arguments (resolution, voxel size, bounds, padding, border).
The same ``(seed, index)`` always gives the same case, so a failure is replayed with
``python tests/core/fuzz_worker.py SEED INDEX INDEX+1``.
"""

import numpy as np

#: kinds of mesh, each a function of the generator; picked uniformly
MESH_KINDS = ("soup", "fan", "strip", "box", "plane", "duplicates", "degenerate", "huge", "tiny",
              "offset", "nan", "inf", "bad_index", "bad_shape", "bad_dtype", "empty", "one")


def _soup(rng, n=None):
    n = n or int(rng.integers(1, 12))
    v = rng.uniform(-1, 1, (3 * n, 3))
    return v, np.arange(3 * n).reshape(n, 3)


def _fan(rng):
    """Triangles around one vertex, some of them repeated: non-manifold edges."""
    k = int(rng.integers(3, 10))
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    v = np.c_[np.cos(ang), np.sin(ang), rng.uniform(-0.3, 0.3, k)]
    v = np.vstack([[0, 0, 0], v])
    t = np.array([[0, 1 + i, 1 + (i + 1) % k] for i in range(k)])
    return v, np.vstack([t, t[rng.integers(0, k, int(rng.integers(0, 4)))]])


def _strip(rng):
    k = int(rng.integers(2, 9))
    x = np.repeat(np.arange(k), 2).astype(float)
    v = np.c_[x, np.tile([0.0, 1.0], k), rng.normal(0, 0.2, 2 * k)]
    t = [[i, i + 1, i + 2] for i in range(2 * k - 2)]
    return v, np.array(t)


def _box(rng):
    lo = rng.uniform(-1, 0, 3)
    hi = lo + rng.uniform(0.05, 2, 3)
    v = np.array([np.where([i & 4, i & 2, i & 1], hi, lo) for i in range(8)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    t = np.array([tri for a, b, c, d in quads for tri in ((a, b, c), (a, c, d))])
    if rng.random() < 0.5:  # an open box: some faces missing
        t = t[rng.random(len(t)) < 0.7] if len(t) else t
        t = t if len(t) else np.array([[0, 1, 3]])
    return v, t


def _plane(rng):
    """A flat mesh (all of it in one plane): the grid is one voxel thick along its normal."""
    v, t = _soup(rng)
    v[:, int(rng.integers(0, 3))] = rng.uniform(-1, 1)
    return v, t


def _duplicates(rng):
    v, t = _soup(rng)
    v = np.vstack([v, v[rng.integers(0, len(v), len(v))]])
    t = np.vstack([t, t + len(t) * 3 * (rng.random() < 0.5)])
    return v, t


def _degenerate(rng):
    """Zero-area triangles (collinear or repeated corners), alone or with some good ones."""
    v, t = _soup(rng)
    m = len(t)
    bad = rng.random(m) < rng.uniform(0.3, 1.0)
    t[bad, 2] = t[bad, int(rng.integers(0, 2))] if rng.random() < 0.5 else t[bad, 2]
    if rng.random() < 0.5:  # collinear instead of a repeated corner
        v[t[bad, 2]] = 0.5 * (v[t[bad, 0]] + v[t[bad, 1]])
    return v, t


def _scaled(rng, lo_exp, hi_exp):
    v, t = _soup(rng)
    return v * 10.0 ** rng.uniform(lo_exp, hi_exp), t


def _offset(rng):
    """A small mesh far from the origin: coordinates large against the mesh's own size."""
    v, t = _soup(rng)
    return v + 10.0 ** rng.uniform(3, 16) * rng.choice([-1, 1], 3), t


def _nonfinite(rng, value):
    v, t = _soup(rng)
    k = int(rng.integers(1, max(2, len(v) // 2)))
    idx = rng.choice(len(v), k, replace=False)
    v[idx, rng.integers(0, 3, k)] = value if value != "mixed" else rng.choice([np.nan, np.inf, -np.inf], k)
    return v, t


def _bad_index(rng):
    v, t = _soup(rng)
    j = rng.integers(0, t.size)
    t.flat[j] = rng.choice([-1, len(v), len(v) + 7, -(2 ** 40), 2 ** 40])
    return v, t


def _bad_shape(rng):
    v, t = _soup(rng)
    choice = int(rng.integers(0, 6))
    if choice == 0:
        return v[:, :2], t
    if choice == 1:
        return v, t[:, :2]
    if choice == 2:
        return v.reshape(-1), t
    if choice == 3:
        return v[None], t
    if choice == 4:
        return v, t.reshape(-1)
    return np.zeros((0, 3)), t


def _bad_dtype(rng):
    v, t = _soup(rng)
    choice = int(rng.integers(0, 6))
    if choice == 0:
        return v.astype(np.float32), t.astype(np.uint16)
    if choice == 1:
        return v, t.astype(np.float64)  # whole numbers as floats: accepted
    if choice == 2:
        return v, t + 0.5  # fractional indices
    if choice == 3:
        return v.astype(str), t
    if choice == 4:
        return v.astype(complex), t
    return v.astype(object), t.astype(bool)


def _empty(rng):
    return rng.uniform(-1, 1, (int(rng.integers(0, 4)), 3)), np.zeros((0, 3), np.int64)


def _one(rng):
    return _soup(rng, 1)


_MAKERS = {
    "soup": _soup, "fan": _fan, "strip": _strip, "box": _box, "plane": _plane,
    "duplicates": _duplicates, "degenerate": _degenerate, "huge": lambda r: _scaled(r, 6, 300),
    "tiny": lambda r: _scaled(r, -300, -6), "offset": _offset,
    "nan": lambda r: _nonfinite(r, np.nan), "inf": lambda r: _nonfinite(r, "mixed"),
    "bad_index": _bad_index, "bad_shape": _bad_shape, "bad_dtype": _bad_dtype, "empty": _empty, "one": _one,
}


def _size_args(rng, v):
    """resolution or voxel_size (mostly sensible, sometimes not), bounds, padding, fill."""
    kw = {}
    r = rng.random()
    if r < 0.6:
        kw["resolution"] = int(rng.integers(2, 25 if rng.random() < 0.9 else 48))
    elif r < 0.8:
        span = np.ptp(v, axis=0).max() if v.ndim == 2 and v.size and v.dtype.kind == "f" else 1.0
        span = span if np.isfinite(span) and span > 0 else 1.0
        kw["voxel_size"] = float(span / rng.uniform(2, 24))
    else:
        kw.update(_bad_size(rng))
    if rng.random() < 0.15:
        kw["bounds"] = _bounds(rng)
    if rng.random() < 0.1:
        kw["padding"] = [0, 2, 0, 2, -1, 1.5][int(rng.integers(0, 6))]
    kw["fill"] = bool(rng.random() < 0.2)
    return kw


_BAD_SIZES = ({"resolution": 0}, {"resolution": -5}, {"resolution": 1}, {"resolution": 2.5},
              {"resolution": True}, {"resolution": np.int32(6)}, {"voxel_size": 0.0}, {"voxel_size": -1.0},
              {"voxel_size": float("nan")}, {"voxel_size": float("inf")}, {"resolution": 8, "voxel_size": 0.1}, {})


def _bad_size(rng):
    return dict(_BAD_SIZES[int(rng.integers(0, len(_BAD_SIZES)))])


def _bounds(rng):
    choice = int(rng.integers(0, 4))
    lo = rng.uniform(-1.5, 0, 3)
    if choice == 0:
        return np.stack([lo, lo + rng.uniform(0.2, 2, 3)])
    if choice == 1:
        return np.stack([lo, lo - 0.5])  # inverted
    if choice == 2:
        return [[0, 0, 0], [1, float("nan"), 1]]
    return [[0, 0], [1, 1]]


def case(seed, index):
    """``(kind, vertices, triangles, voxelize keyword arguments, border)`` of case ``index``."""
    rng = np.random.default_rng([seed, index])
    kind = MESH_KINDS[int(rng.integers(0, len(MESH_KINDS)))]
    v, t = _MAKERS[kind](rng)
    kw = _size_args(rng, np.asarray(v))
    borders = ("empty", "solid") * 6 + ("EMPTY", "wall", None)
    return kind, v, t, kw, borders[int(rng.integers(0, len(borders)))]
