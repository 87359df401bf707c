"""Synthetic voxel scenes for the demo, the tests and the benchmarks.

Both scenes are boolean grids (True = scene voxel S), axes (x, y, z) with z up, laid out
in fractions of the grid size so that the same rooms appear at every resolution.
Everything is deterministic for a given ``seed``.
"""

from __future__ import annotations

import math

import numpy as np


def _box(grid: np.ndarray, lo, hi) -> None:
    """Fill the voxels [lo, hi) (clipped to the grid) with scene."""
    sl = tuple(slice(max(0, int(a)), max(0, min(n, int(b)))) for a, b, n in zip(lo, hi, grid.shape))
    grid[sl] = True


def _table(grid, x0, x1, y0, y1, height, top, leg) -> None:
    """A table top at ``height`` (thickness ``top``) on four ``leg`` x ``leg`` legs."""
    _box(grid, (x0, y0, height), (x1, y1, height + top))
    for x in (x0, x1 - leg):
        for y in (y0, y1 - leg):
            _box(grid, (x, y, 0), (x + leg, y + leg, height))


def two_rooms(n: int, *, seed: int = 0, height: int | None = None) -> np.ndarray:
    """Two furnished rooms joined by a narrow door, as an (n, n, height) scene grid.

    Parameters
    ----------
    n : int, at least 16
        Grid size along x and y; the height (z) is ``n // 2``.
    height : int, optional
        Grid size along z; ``n // 2`` by default (``n`` gives the benchmark's n³ grids).
    seed : int
        Jitters the furniture and the door by a few hundredths of ``n``; the same seed
        always gives the same grid.

    Returns
    -------
    (n, n, height) bool array, True = scene voxel.

    Notes
    -----
    A closed outer shell (walls, floor at z = 0, ceiling) of thickness
    ``t = max(1, n // 64)``; a dividing wall across x near ``0.55 n`` with a door
    ``max(2, n // 32)`` voxels wide (4 at n = 128) and about 60 % of the height; in
    the first room a table on four legs, a box and a pillar, in the second room a
    lower table, two boxes and two pillars. Positions are fractions of ``n``, so the
    layout is the same at every resolution and the features scale with ``n``. The
    shell lies on the grid's boundary voxels, so ``border="empty"`` and
    ``border="solid"`` give the same analysis.

    Examples
    --------
    >>> g = two_rooms(32)
    >>> g.shape, g.dtype
    ((32, 32, 16), dtype('bool'))
    >>> bool(g[0].all() and g[:, :, 0].all())  # closed shell
    True
    >>> bool((two_rooms(32, seed=3) == two_rooms(32, seed=3)).all())
    True
    """
    if int(n) != n or n < 16:
        raise ValueError(f"two_rooms needs n >= 16; got {n!r}")
    n = int(n)
    h = n // 2 if height is None else int(height)
    if h < 8:
        raise ValueError(f"two_rooms needs a height of at least 8 voxels; got {h}")
    rng = np.random.default_rng(seed)

    def j(frac, spread=0.02):  # a jittered fraction of n, in voxels
        return int(round((frac + rng.uniform(-spread, spread)) * n))

    t = max(1, n // 64)
    g = np.zeros((n, n, h), bool)
    # outer shell
    _box(g, (0, 0, 0), (t, n, h))
    _box(g, (n - t, 0, 0), (n, n, h))
    _box(g, (0, 0, 0), (n, t, h))
    _box(g, (0, n - t, 0), (n, n, h))
    _box(g, (0, 0, 0), (n, n, t))
    _box(g, (0, 0, h - t), (n, n, h))
    # dividing wall with a door
    wx = j(0.55, 0.01)
    _box(g, (wx, 0, 0), (wx + t, n, h))
    door_w = max(2, n // 32)
    dy = j(0.30)
    door_h = max(2, int(round(0.6 * h)))
    g[wx:wx + t, dy:dy + door_w, t:t + door_h] = False
    leg = max(1, n // 64)
    top = max(1, n // 64)
    # room 1 (x < wx): a table, a box, a pillar
    _table(g, j(0.15), j(0.40), j(0.55), j(0.80), t + int(0.30 * h), top, leg)
    _box(g, (j(0.08), j(0.10), 0), (j(0.20), j(0.22), t + int(0.25 * h)))
    px, py, pw = j(0.35), j(0.25), max(1, n // 24)
    _box(g, (px, py, 0), (px + pw, py + pw, h))
    # room 2 (x > wx): a low table, two boxes, two pillars
    _table(g, j(0.68), j(0.88), j(0.20), j(0.38), t + int(0.22 * h), top, leg)
    _box(g, (j(0.80), j(0.70), 0), (j(0.92), j(0.90), t + int(0.40 * h)))
    _box(g, (j(0.62), j(0.82), 0), (j(0.70), j(0.90), t + int(0.15 * h)))
    for fx, fy in ((0.72, 0.55), (0.85, 0.50)):
        px, py = j(fx), j(fy)
        _box(g, (px, py, 0), (px + pw, py + pw, h))
    return g


def moved_grid(scene, n, shift=(0, 0, 0), angle=0.0, fill=True):
    """Voxelize a sample scene moved by ``shift`` voxels and turned ``angle`` degrees about z,
    on a grid fixed to the unmoved scene's bounds (two voxels of margin), so the move is a
    sub-voxel one: the stability tests and the regions benchmark.

    Returns ``(grid, fwd, back)``: the :class:`core.VoxelGrid` and the maps of world points
    from the unmoved scene to the moved one and back.
    """
    from ..voxels.voxelize import voxelize

    lo, hi = scene.bounds
    vs = float((hi - lo).max() / n)
    c0 = (lo + hi) / 2
    a = math.radians(angle)
    rot = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    d = np.asarray(shift, float) * vs

    def fwd(p):
        return (np.asarray(p) - c0) @ rot.T + c0 + d

    def back(p):
        return (np.asarray(p) - c0 - d) @ rot + c0

    grid = voxelize(fwd(scene.vertices), scene.triangles, voxel_size=vs, bounds=[lo - 2 * vs, hi + 2 * vs],
                    fill=fill)
    return grid, fwd, back
