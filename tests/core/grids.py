"""Seeded random voxel grids of many kinds, for checking the core against the oracles."""

from __future__ import annotations

import numpy as np

KINDS = ("noise", "boxes", "plane_holes", "rooms", "mixture", "empty", "full", "single", "thin")


def make(kind: str, rng: np.random.Generator, max_side: int = 7) -> np.ndarray:
    """One grid of the given kind, with every side between 1 and ``max_side``."""
    shape = tuple(int(v) for v in rng.integers(1, max_side + 1, 3))
    if kind == "noise":
        return rng.random(shape) < rng.choice([0.03, 0.1, 0.25, 0.5, 0.8])
    if kind == "boxes":
        s = np.zeros(shape, bool)
        for _ in range(rng.integers(1, 4)):
            lo = [rng.integers(0, n) for n in shape]
            hi = [rng.integers(a, n) + 1 for a, n in zip(lo, shape)]
            s[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = True
        return s
    if kind == "plane_holes":
        s = np.zeros(shape, bool)
        ax = rng.integers(0, 3)
        idx = [slice(None)] * 3
        idx[ax] = int(rng.integers(0, shape[ax]))
        s[tuple(idx)] = True
        s &= ~(rng.random(shape) < 0.15)
        return s
    if kind == "rooms":
        s = np.zeros(shape, bool)
        for ax in range(3):
            if shape[ax] > 2 and rng.random() < 0.7:
                idx = [slice(None)] * 3
                idx[ax] = int(rng.integers(1, shape[ax] - 1))
                s[tuple(idx)] = True
        door = tuple(int(rng.integers(0, n)) for n in shape)
        s[door] = False
        return s
    if kind == "mixture":
        return make_on(shape, rng)
    if kind == "empty":
        return np.zeros(shape, bool)
    if kind == "full":
        return np.ones(shape, bool)
    if kind == "single":
        s = np.zeros(shape, bool)
        s[tuple(int(rng.integers(0, n)) for n in shape)] = True
        return s
    if kind == "thin":
        shape = list(shape)
        shape[int(rng.integers(0, 3))] = 1
        return rng.random(tuple(shape)) < rng.choice([0.1, 0.3])
    raise ValueError(kind)


def make_on(shape, rng):
    """A mixture: boxes, a wall with a door and sparse noise on one grid."""
    s = rng.random(shape) < 0.04
    for _ in range(rng.integers(1, 3)):
        lo = [rng.integers(0, n) for n in shape]
        hi = [min(n, a + rng.integers(1, 3)) for a, n in zip(lo, shape)]
        s[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = True
    ax = int(rng.integers(0, 3))
    if shape[ax] > 2:
        idx = [slice(None)] * 3
        idx[ax] = int(rng.integers(1, shape[ax] - 1))
        s[tuple(idx)] = True
        s[tuple(int(rng.integers(0, n)) for n in shape)] = False
    return s


def cases(n: int, seed: int, max_side: int = 7):
    """``n`` (kind, grid) pairs cycling through every kind."""
    rng = np.random.default_rng(seed)
    for i in range(n):
        kind = KINDS[i % len(KINDS)]
        yield kind, make(kind, rng, max_side)
