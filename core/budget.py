"""Memory budget of a voxel grid: estimate before allocating, refuse in words, suggest a fit.

The figures are bytes per voxel of the whole run (voxelizing, then the core's analysis), so
a grid is refused before anything large is allocated rather than failing half-way.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import importlib
import math
import threading

import numpy as np

# Peak bytes per voxel of core.analyze at its default settings (the region hierarchy, merge=0.45),
# the grid itself not counted: measured by bench/bench_memory.py as the peak resident set over
# the voxel count, each run in a fresh process, with 1 and 2 threads: 18.2-22.0 at resolution 256
# on two_rooms and the three shared real scenes, 22.1 on OpenArena and 24.1 on two_rooms at 512
# (the opening's 32-bit keys). Results kept: D, Ω, the int32 forest, region roots, the paper's
# labels and the merged labels (made by a lookup table; their portals and region graph come from
# the paper's, without a grid pass). Rounded up from 24.1.
CORE_BYTES_PER_VOXEL = 25
# ... plus what does not grow with the grid: the interpreter's and NumPy's buffers, and for
# each thread its stack and heap (measured: 2.5-5 MB a thread at resolution 128).
CORE_FIXED_BYTES = 8 * 2**20
CORE_THREAD_BYTES = 4 * 2**20
# Grids of at least this many voxels, analysed on several cores, sweep in worker processes
# (core.analysis.workers), one fewer than the threads; each costs its interpreter, NumPy and the
# core (measured: 40 MB resident once started). Their share of the sweeps' scratch is in the
# bytes per voxel (it is what a second thread's was). Below it (about 203³) one process is
# faster: every array a worker shares is fresh shared memory, whose pages cost 4-6 us each to
# fault in on the benchmark machine, where one process reuses the pages of its heap
# (kept_pages). Measured there: OpenArena and Sponza at 256 (6.0 and 4.5 M voxels) and
# two_rooms at 192³ (7.1 M) ran 5-15 % slower on two processes than on one; two_rooms at 224³
# (11.2 M) 10-25 % faster.
PROCESS_MIN_VOXELS = 1 << 23
CORE_PROCESS_BYTES = 48 * 2**20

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


def _glibc(name: str, argtypes):
    """The C library's function ``name`` (returning int), or None where the C library has
    none (macOS, Windows, musl: ``malloc_trim`` and ``mallopt`` are glibc's)."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        func = getattr(libc, name)
    except (OSError, AttributeError, TypeError):
        return None
    func.argtypes, func.restype = argtypes, ctypes.c_int
    return func


_TRIM = _glibc("malloc_trim", [ctypes.c_size_t])
_MALLOPT = _glibc("mallopt", [ctypes.c_int, ctypes.c_int]) if _TRIM is not None else None
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_KEEP_BYTES = 2**31 - 1  # blocks up to this size come from, and go back to, the heap while kept
_GLIBC_DEFAULT = 128 * 1024  # glibc's initial thresholds for both
_KEEP_STATE = {"depth": 0}


def _hugepage_toggle():
    """NumPy's switch for ``madvise(MADV_HUGEPAGE)`` on large arrays (the one the environment
    variable NUMPY_MADVISE_HUGEPAGE sets at import), or None where this NumPy has none."""
    for name in ("numpy._core.multiarray", "numpy.core.multiarray"):
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        toggle = getattr(module, "_set_madvise_hugepage", None)
        if toggle is not None:
            return toggle
    return None


_HUGEPAGES = _hugepage_toggle()
_PAGES_LOCK = threading.Lock()
_PAGES_STATE = {"depth": 0, "before": None}  # analyses inside small_pages; the hint before the first


@contextlib.contextmanager
def small_pages():
    """Within the block, NumPy asks for no transparent huge pages for its large arrays.

    On Linux with ``transparent_hugepage`` set to ``madvise`` (a common default), NumPy marks
    every array of 4 MB or more for huge pages. On the shared benchmark machine (a virtual
    machine) faulting them in cost more system time than small pages: 0.9-1.2 s in one 256³
    analysis against 0.53-0.55 s, for about the same user time (docs/bench_core.md). The core
    allocates and frees its grids stage by stage, so it turns the hint off while it runs and
    restores it when the last of any concurrent analyses leaves. The values computed are the
    same either way; where this NumPy has no such switch nothing changes.
    """
    if _HUGEPAGES is None:
        yield
        return
    def enter():
        _PAGES_STATE["before"] = _HUGEPAGES(False)

    with _outermost(_PAGES_STATE, enter, lambda: _HUGEPAGES(_PAGES_STATE["before"])):
        yield


@contextlib.contextmanager
def _outermost(state: dict, enter, leave):
    """``enter()`` as the first of nested or concurrent blocks on ``state`` enters, ``leave()``
    as the last leaves (also after an error)."""
    with _PAGES_LOCK:
        if state["depth"] == 0:
            enter()
        state["depth"] += 1
    try:
        yield
    finally:
        with _PAGES_LOCK:
            state["depth"] -= 1
            if state["depth"] == 0:
                leave()


def release_free_memory(force: bool = False) -> None:
    """Give the pages of freed temporaries back to the system (glibc only; elsewhere nothing).

    glibc keeps freed blocks of up to 32 MB in its heaps, where the next, larger, array
    cannot use them; between the stages of :func:`core.analyze` that kept 4-8 bytes a voxel
    resident for nothing, which :data:`CORE_BYTES_PER_VOXEL` would otherwise have to cover.
    Inside :func:`kept_pages` only ``force`` gives them back (the block keeps them on purpose).
    """
    if _TRIM is not None and (force or _KEEP_STATE["depth"] == 0):
        _TRIM(0)


@contextlib.contextmanager
def kept_pages():
    """Within the block, freed arrays stay in the process for the next ones (glibc only):
    large arrays come from the heap instead of fresh mappings, and freed ones are not handed
    back to the system, so that the next stage's arrays reuse pages already faulted in.

    On the benchmark machine (a virtual machine) a fresh 4 KiB page costs about 4 us to
    fault in (``bench/bench_pages.py``); a 256³ analysis faulted in 825 MB of them, a
    quarter of its time in system calls. When the last of any concurrent blocks leaves,
    glibc's initial thresholds (128 KiB, fixed from then on) are set again and the free
    memory is given back. Elsewhere nothing changes.
    """
    if _MALLOPT is None:
        yield
        return
    def thresholds(value):
        _MALLOPT(_M_MMAP_THRESHOLD, value)
        _MALLOPT(_M_TRIM_THRESHOLD, value)

    def leave():
        thresholds(_GLIBC_DEFAULT)
        _TRIM(0)

    with _outermost(_KEEP_STATE, lambda: thresholds(_KEEP_BYTES), leave):
        yield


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
