"""Memory budget of a voxel grid: estimate before allocating, refuse in words, suggest a fit.

The figures are bytes per voxel of the whole run (voxelizing, then the core's analysis), so
a grid is refused before anything large is allocated rather than failing half-way.
"""

from __future__ import annotations

import math

import numpy as np

# Peak bytes per voxel of core.analyze at its default settings, the grid itself not counted:
# the largest peak resident set over the voxel count that bench/bench_memory.py measured, rounded
# up (docs/memory_and_threads.md, "Where the budget's constants come from", has the figures).
CORE_BYTES_PER_VOXEL = 25
# ... plus what does not grow with the grid: the interpreter's and NumPy's buffers, and for
# each thread its stack and heap.
CORE_FIXED_BYTES = 8 * 2**20
CORE_THREAD_BYTES = 4 * 2**20
# Grids of at least this many voxels (about 203³), analysed on several cores, sweep in worker
# processes (core._runtime.workers), one fewer than the threads, each costing its interpreter,
# NumPy and the core; below it one process is faster (a worker's arrays are fresh shared memory,
# whose pages fault in anew). Their share of the sweeps' scratch is in the bytes per voxel.
PROCESS_MIN_VOXELS = 1 << 23
CORE_PROCESS_BYTES = 48 * 2**20

# What one core.extract is expected to add to the peak resident set (stats["memory_mb"]), as
# opposed to the budget's bound above: pages the analysis never writes (large solid blocks, such
# as the sealed pockets left out by default) are never resident. Least-squares fit to 40 measured
# runs (10 scenes at two resolutions, every empty voxel modelled and not; docs/memory_and_threads.md).
EXPECTED_BYTES_PER_VOXEL = 18.5
EXPECTED_BYTES_PER_EMPTY_VOXEL = 6.9
EXPECTED_FIXED_BYTES = int(4.9 * 2**20)

# Peak bytes per voxel of core.voxelize: the bool grid itself, the fill's parity grids
# (three bool grids and a uint8 count) and core.keep_reachable's labels (uint32).
GRID_BYTES_PER_VOXEL = 1
VOXELIZE_BYTES_PER_VOXEL = 6

# Default budget when the caller gives none: what a 16 GB machine can spare for one run.
DEFAULT_MAX_BYTES = 4 * 2**30

# Share of the memory available now that core.analyze takes by default (the rest is left to
# Blender, the scene and the other programs running).
AVAILABLE_SHARE = 0.75


def estimate_bytes(shape, *, analysis: bool = True) -> int:
    """Peak bytes to voxelize a grid of ``shape`` and (if ``analysis``) run the core on it.

    Examples
    --------
    >>> estimate_bytes((100, 100, 100))
    26000000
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


def available_bytes():
    """Memory available to a new allocation now, in bytes (``MemAvailable`` of
    ``/proc/meminfo``), or None where the system does not say (macOS, Windows)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def default_analysis_max_bytes() -> int:
    """The budget of :func:`core.analyze` when it is given none: :data:`AVAILABLE_SHARE` of
    :func:`available_bytes`, or :data:`DEFAULT_MAX_BYTES` where that is unknown."""
    avail = available_bytes()
    return DEFAULT_MAX_BYTES if avail is None else int(avail * AVAILABLE_SHARE)


def expected_bytes(voxels: int, empty: int, processes: int = 0) -> int:
    """What an extraction of a grid of ``voxels`` voxels, ``empty`` of them empty and modelled, is
    expected to add to the peak memory, its ``processes`` worker processes counted.

    Examples
    --------
    >>> round(expected_bytes(2**20, 2**20) / 2**20, 1)
    30.3
    """
    return int(voxels * EXPECTED_BYTES_PER_VOXEL + empty * EXPECTED_BYTES_PER_EMPTY_VOXEL + EXPECTED_FIXED_BYTES
               + max(0, int(processes)) * CORE_PROCESS_BYTES)


def analysis_bytes(shape, threads: int = 1, processes=None) -> int:
    """Peak bytes of :func:`core.analyze` on a grid of ``shape`` with ``threads`` threads, the
    grid itself not counted, its worker processes counted (``processes``; None: as the
    analysis would start them, ``threads - 1`` for a grid of :data:`PROCESS_MIN_VOXELS` or more).

    Examples
    --------
    >>> analysis_bytes((100, 100, 100)) == 100**3 * CORE_BYTES_PER_VOXEL + CORE_FIXED_BYTES + CORE_THREAD_BYTES
    True
    >>> analysis_bytes((256, 256, 256), 2) - analysis_bytes((256, 256, 256), 2, processes=0) == CORE_PROCESS_BYTES
    True
    """
    voxels, threads = math.prod(int(n) for n in shape), max(1, int(threads))
    if processes is None:
        processes = threads - 1 if voxels >= PROCESS_MIN_VOXELS else 0
    return (voxels * CORE_BYTES_PER_VOXEL + CORE_FIXED_BYTES + threads * CORE_THREAD_BYTES
            + max(0, int(processes)) * CORE_PROCESS_BYTES)


def check_analysis(shape, max_bytes=None, threads: int = 1) -> None:
    """Refuse, with a ValueError that says what fits, a grid whose analysis needs more than
    ``max_bytes`` (None: :func:`default_analysis_max_bytes`).

    Examples
    --------
    >>> check_analysis((100, 100, 100), max_bytes=10**9)
    >>> check_analysis((400, 200, 100), max_bytes=10**8)
    Traceback (most recent call last):
    ...
    ValueError: the analysis of a 400 x 200 x 100 voxel grid (8.0 M voxels) needs about 212.6 MB, \
more than max_bytes = 100.0 MB; the largest grid of the same proportions that fits has 302 voxels \
along its longest axis (302 x 151 x 76): lower the resolution, analyse a smaller part of the scene, \
or raise max_bytes
    """
    if max_bytes is None:
        limit, what = default_analysis_max_bytes(), "the memory budget"
    else:
        if isinstance(max_bytes, bool) or not isinstance(max_bytes, (int, float, np.integer, np.floating)) \
                or not max_bytes > 0:
            raise ValueError(f"max_bytes must be a positive number of bytes, or None; got {max_bytes!r}")
        limit, what = int(max_bytes), "max_bytes"
    need = analysis_bytes(shape, threads)
    if need <= limit:
        return
    shape = tuple(int(n) for n in shape)
    fixed = analysis_bytes((0,), threads, processes=threads - 1 if math.prod(shape) >= PROCESS_MIN_VOXELS else 0)
    fits = resolution_that_fits(shape, max(0, limit - fixed), per_voxel=CORE_BYTES_PER_VOXEL)
    if fits:
        advice = (f"the largest grid of the same proportions that fits has {fits} voxels along its "
                  f"longest axis ({' x '.join(map(str, grid_shape(shape, max(shape) / fits)))})")
    else:
        advice = "not even a one-voxel grid fits"
    share = f" ({AVAILABLE_SHARE:.0%} of the memory available now)" if max_bytes is None else ""
    raise ValueError(
        f"the analysis of a {' x '.join(map(str, shape))} voxel grid ({math.prod(shape) / 1e6:.1f} M voxels) "
        f"needs about {format_bytes(need)}, more than {what} = {format_bytes(limit)}{share}; {advice}: "
        f"lower the resolution, analyse a smaller part of the scene, or raise max_bytes"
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


def resolution_that_fits(extent, max_bytes: int, padding: int = 0, per_voxel=None) -> int:
    """Largest resolution (voxels along the longest side of ``extent``) whose grid needs at most
    ``max_bytes`` at ``per_voxel`` bytes a voxel (default :func:`bytes_per_voxel`, the whole
    run's); 0 if not even one voxel per side fits."""
    max_voxels = int(max_bytes) // (bytes_per_voxel() if per_voxel is None else int(per_voxel))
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
    >>> suggest_resolution([10.0, 5.0, 3.0], 0.001, max_bytes=29_000_000)
    190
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
