"""Brute-force oracles, written straight from the paper's definitions (tiny grids only).

Nothing here is clever: every quantity is the definition evaluated over all pairs of
voxels (NumPy broadcasting instead of Python loops, nothing more), so that the fast code
in core/ can be checked against it.
"""

from __future__ import annotations

import numpy as np

FACE_AXES = ((1, 0, 0), (0, 1, 0), (0, 0, 1))


def coords(shape) -> np.ndarray:
    """(V, 3) voxel coordinates in C order."""
    return np.indices(shape).reshape(3, -1).T


def cheb(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Definition 1, d∞ between every row of ``a`` and every row of ``b``: (len(a), len(b))."""
    return np.abs(a[:, None, :] - b[None, :, :]).max(axis=2)


def distance(solid: np.ndarray, border: str = "empty") -> np.ndarray:
    """Definition 2: D(x) = min over y in S of d∞(x, y); border='solid' adds one outside layer."""
    shape = solid.shape
    x = coords(shape)
    scene = x[solid.reshape(-1)]
    if border == "solid":
        big = np.indices(tuple(n + 2 for n in shape)).reshape(3, -1).T - 1
        outside = ((big < 0) | (big >= np.array(shape))).any(axis=1)
        scene = np.concatenate([scene, big[outside]])
    return cheb(x, scene).min(axis=1).reshape(shape)


def ball_matrix(dist: np.ndarray) -> np.ndarray:
    """Definition 3: M[y, x] is True when voxel x lies in the maximal ball B(y)."""
    x = coords(dist.shape)
    return cheb(x, x) < dist.reshape(-1)[:, None]


def opening(dist: np.ndarray):
    """Definition 4, and the (V, V) matrix C[x, y]: y is the centre of a maximal ball of radius Ω(x) containing x."""
    m = ball_matrix(dist)
    d = dist.reshape(-1)
    val = np.where(m, d[:, None], 0)  # val[y, x] = D(y) if x in B(y)
    om = val.max(axis=0)
    centres = (m & (d[:, None] == om[None, :]) & (om[None, :] > 0)).T
    return om.reshape(dist.shape), centres


def components(mask: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Maximal 6-connected sets of ``mask`` voxels with equal ``values``; labels 1..n by first voxel in C order."""
    shape = mask.shape
    flat_mask = mask.reshape(-1)
    vals = values.reshape(-1)
    lab = np.zeros(flat_mask.size, np.int64)
    n = 0
    for v in range(flat_mask.size):
        if not flat_mask[v] or lab[v]:
            continue
        n += 1
        lab[v] = n
        stack = [v]
        while stack:
            a = stack.pop()
            p = np.unravel_index(a, shape)
            for ax in range(3):
                for s in (-1, 1):
                    q = list(p)
                    q[ax] += s
                    if 0 <= q[ax] < shape[ax]:
                        b = int(np.ravel_multi_index(q, shape))
                        if flat_mask[b] and not lab[b] and vals[b] == vals[a]:
                            lab[b] = n
                            stack.append(b)
    return lab.reshape(shape)


def forest_labels(forest: np.ndarray, roots_labels: np.ndarray, solid: np.ndarray) -> np.ndarray:
    """Definition 9: follow parents to a root and take its region-root label."""
    f = forest.reshape(-1)
    rl = roots_labels.reshape(-1)
    out = np.zeros(f.size, np.int64)
    for v in range(f.size):
        if solid.reshape(-1)[v]:
            continue
        a = v
        while f[a] != a:
            a = f[a]
        out[v] = rl[a]
    return out.reshape(forest.shape)


def portal_faces(labels: np.ndarray) -> dict:
    """Definition 12: {(a, b): set of (i, j, k, axis)} for every 2-face between 6-adjacent voxels of regions a < b."""
    out = {}
    shape = labels.shape
    for x in coords(shape):
        for ax, step in enumerate(FACE_AXES):
            y = x + step
            if y[ax] >= shape[ax]:
                continue
            a, b = labels[tuple(x)], labels[tuple(y)]
            if a > 0 and b > 0 and a != b:
                out.setdefault((min(a, b), max(a, b)), set()).add((*map(int, x), ax))
    return out


def is_6_connected(mask: np.ndarray) -> bool:
    """True when the voxels of ``mask`` form one 6-connected set (or none)."""
    if not mask.any():
        return True
    return components(mask, np.zeros(mask.shape, np.int8)).max() == 1


def square_pdf(o, d, centres, axis, side, prob) -> np.ndarray:
    """Solid-angle density of directions ``d`` from ``o`` for a uniform point on squares chosen
    with probability ``prob``: every ray against every square, summed over the crossings."""
    o = np.asarray(o, float)
    others = np.array([[1, 2], [0, 2], [0, 1]])
    out = np.zeros(len(d))
    for f in range(len(centres)):
        a = axis[f]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (centres[f, a] - o[a]) / d[:, a]
        p = o + t[:, None] * d
        inside = np.all(np.abs(p[:, others[a]] - centres[f, others[a]]) < 0.5 * side[f], axis=1)
        hit = np.isfinite(t) & (t > 0) & inside
        with np.errstate(divide="ignore", invalid="ignore"):
            out += np.where(hit, prob[f] / side[f] ** 2 * t * t / np.abs(d[:, a]), 0.0)
    return out
