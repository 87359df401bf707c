"""Brute-force oracles, written straight from the paper's definitions (tiny grids only).

Nothing here is clever: each function is the definition, loop for loop, so that the
fast code in core/ can be checked against it.
"""

from __future__ import annotations

import itertools

import numpy as np


def voxels(shape):
    return list(itertools.product(*(range(n) for n in shape)))


def cheb(x, y):
    return max(abs(a - b) for a, b in zip(x, y))


def distance(solid, border="empty"):
    """Definition 2: D(x) = min over y in S of d∞(x, y); border='solid' adds the outside layer."""
    shape = solid.shape
    scene = [v for v in voxels(shape) if solid[v]]
    if border == "solid":
        # one layer of scene voxels around the grid
        for v in itertools.product(*(range(-1, n + 1) for n in shape)):
            if any(c < 0 or c >= n for c, n in zip(v, shape)):
                scene.append(v)
    out = np.zeros(shape, np.int64)
    for x in voxels(shape):
        out[x] = min(cheb(x, y) for y in scene)
    return out


def ball(y, dist):
    """Definition 3: B(y) = {x in G : d∞(x, y) < D(y)}."""
    return [x for x in voxels(dist.shape) if cheb(x, y) < dist[y]]


def opening_and_centres(dist):
    """Definition 4, plus for each voxel the set of centres of maximal balls of radius Ω(x) containing x."""
    shape = dist.shape
    om = np.zeros(shape, np.int64)
    centres = {x: [] for x in voxels(shape)}
    for y in voxels(shape):
        r = dist[y]
        if r == 0:
            continue
        for x in ball(y, dist):
            if r > om[x]:
                om[x] = r
                centres[x] = [y]
            elif r == om[x]:
                centres[x].append(y)
    return om, centres


def flat(v, shape):
    return int(np.ravel_multi_index(v, shape))


def components(mask, values, shape):
    """Maximal 6-connected sets of voxels in ``mask`` with equal ``values`` (Definitions 5 and 8)."""
    label = {}
    comps = []
    for v in voxels(shape):
        if not mask[v] or v in label:
            continue
        stack, comp = [v], []
        label[v] = len(comps)
        while stack:
            a = stack.pop()
            comp.append(a)
            for ax in range(3):
                for s in (-1, 1):
                    b = list(a)
                    b[ax] += s
                    b = tuple(b)
                    if all(0 <= c < n for c, n in zip(b, shape)) and mask[b] and b not in label and values[b] == values[a]:
                        label[b] = len(comps)
                        stack.append(b)
        comps.append(comp)
    return comps
