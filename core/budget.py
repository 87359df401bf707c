"""Memory budget of a voxel grid: estimate before allocating, refuse in words, suggest a fit.

The figures are bytes per voxel of the whole run (voxelizing, then the core's analysis), so
a grid is refused before anything large is allocated rather than failing half-way.
"""

from __future__ import annotations

import math

import numpy as np

# Peak bytes per voxel of core.analyze (distance, opening, forest, labels...): measured by
# bench/bench_core.py as the peak resident set over the grid, 22.1-24.3 at 128³-384³
# (results kept: D, Ω, the int32 forest, region roots, labels); rounded up for headroom.
CORE_BYTES_PER_VOXEL = 26

# Peak bytes per voxel of core.voxelize: the bool grid itself, the fill's parity grids
# (three bool grids and a uint8 count) and core.keep_reachable's labels (uint32).
GRID_BYTES_PER_VOXEL = 1
VOXELIZE_BYTES_PER_VOXEL = 6

# Default budget when the caller gives none: what a 16 GB machine can spare for one run.
DEFAULT_MAX_BYTES = 4 * 2**30


def estimate_bytes(shape, *, analysis: bool = True) -> int:
    """Peak bytes to voxelize a grid of ``shape`` and (if ``analysis``) run the core on it.

    Examples
    --------
    >>> estimate_bytes((100, 100, 100))
    27000000
    """
    return math.prod(int(n) for n in shape) * bytes_per_voxel(analysis=analysis)


def bytes_per_voxel(*, analysis: bool = True) -> int:
    """Peak bytes per voxel: the voxelizer's, or (the two do not overlap) the grid's plus the core's."""
    if not analysis:
        return VOXELIZE_BYTES_PER_VOXEL
    return max(VOXELIZE_BYTES_PER_VOXEL, GRID_BYTES_PER_VOXEL + CORE_BYTES_PER_VOXEL)


def check(shape, max_bytes, extent, padding, asked: str) -> int:
    """The one budget check: return the bytes a grid of ``shape`` needs, or refuse it in words.

    Parameters
    ----------
    shape : the grid's voxels per axis.
    max_bytes : int or None (None: :data:`DEFAULT_MAX_BYTES`).
    extent, padding : the world size the grid covers and the padding voxels around it, to
        say which resolution would fit.
    asked : how the user asked for this grid ("resolution 2000"), for the message.

    Raises
    ------
    ValueError, naming the grid, the bytes needed, the budget and the resolution that fits.
    """
    limit = DEFAULT_MAX_BYTES if max_bytes is None else int(max_bytes)
    need = estimate_bytes(shape)
    if need <= limit:
        return need
    fits = resolution_that_fits(extent, limit, padding)
    advice = (f"resolution={fits} (voxel_size {float(np.max(extent)) / fits:.4g}) fits" if fits
              else "not even one voxel per side fits")
    voxels = math.prod(int(n) for n in shape)
    raise ValueError(
        f"{asked} needs a {' x '.join(map(str, shape))} grid = {voxels / 1e6:.1f} M voxels, about "
        f"{format_bytes(need)} to voxelize and analyse; the memory budget is {format_bytes(limit)}. "
        f"{advice}; or use tighter bounds, or raise the memory budget"
    )


def format_bytes(n: float) -> str:
    for unit in ("bytes", "KB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1000
    raise AssertionError


def grid_shape(extent, voxel_size: float, padding: int = 0) -> tuple[int, int, int]:
    """Voxels per axis covering ``extent`` (world units) with cubes of ``voxel_size``, plus
    ``padding`` voxels on each side; at least one voxel per axis."""
    ext = np.asarray(extent, dtype=np.float64)
    # a relative 1e-9 slack so that extent / voxel_size = 100 exactly is 100, not 101
    n = np.ceil(ext / voxel_size * (1 - 1e-9)).astype(np.int64) + 2 * int(padding)
    return tuple(int(max(1, k)) for k in n)


def resolution_that_fits(extent, max_bytes: int, padding: int = 0) -> int:
    """Largest resolution (voxels along the longest side of ``extent``) whose grid needs at most
    ``max_bytes`` (:func:`estimate_bytes`); 0 if not even one voxel per side fits."""
    max_voxels = int(max_bytes) // bytes_per_voxel()
    longest = float(np.max(extent))
    lo, hi = 0, 1
    while math.prod(grid_shape(extent, longest / hi, padding)) <= max_voxels:
        lo, hi = hi, hi * 2
        if hi > 1 << 24:
            return lo
    while hi - lo > 1:  # invariant: lo fits (or is 0), hi does not
        mid = (lo + hi) // 2
        if math.prod(grid_shape(extent, longest / mid, padding)) <= max_voxels:
            lo = mid
        else:
            hi = mid
    return lo


def suggest_resolution(extent, narrowest_opening: float, *, voxels_across: int = 2, padding: int = 1,
                       max_bytes=None) -> int:
    """Resolution that resolves the narrowest opening of interest by ``voxels_across`` voxels
    (at least 2 keep it open), capped by the memory budget.

    Parameters
    ----------
    extent : (3,) floats, size of the bounds to voxelize, world units.
    narrowest_opening : float, world units; the width of the narrowest door, gap or window
        that must stay open in the grid.
    voxels_across : int >= 2, voxels of the grid across the opening (3 leaves a margin for
        rotations and the lattice's phase).
    padding : int, the padding ``core.voxelize`` adds on each side.
    max_bytes : int or None; None uses :data:`DEFAULT_MAX_BYTES`.

    Returns
    -------
    int, voxels along the longest side of ``extent`` (``core.voxelize(resolution=...)``).

    Notes
    -----
    With voxels of half the opening's width, a wall voxelized by ``core.voxelize`` takes the
    voxels whose centre is within half a voxel of it, so at least one voxel across the
    opening stays empty and the two sides stay 6-connected.

    Examples
    --------
    >>> suggest_resolution([10.0, 5.0, 3.0], 0.5)
    40
    >>> suggest_resolution([10.0, 5.0, 3.0], 0.5, voxels_across=3)
    60
    >>> suggest_resolution([10.0, 5.0, 3.0], 0.001, max_bytes=27_000_000)
    183
    """
    ext = np.asarray(extent, dtype=np.float64)
    if ext.shape != (3,) or not np.isfinite(ext).all() or (ext < 0).any() or ext.max() <= 0:
        raise ValueError(f"extent must be three non-negative sizes, not all zero; got {extent!r}")
    if not (np.isfinite(narrowest_opening) and narrowest_opening > 0):
        raise ValueError(f"the narrowest opening must be a positive width; got {narrowest_opening!r}")
    if isinstance(voxels_across, bool) or not isinstance(voxels_across, (int, np.integer)) or voxels_across < 2:
        raise ValueError(f"voxels_across must be a whole number >= 2; got {voxels_across!r}")
    max_bytes = DEFAULT_MAX_BYTES if max_bytes is None else int(max_bytes)
    wanted = max(1, math.ceil(voxels_across * ext.max() / narrowest_opening * (1 - 1e-12)))
    return int(min(wanted, resolution_that_fits(ext, max_bytes, padding)))
