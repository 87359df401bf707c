"""The allocator's side of the analysis: small pages, freed pages kept, free memory returned.

None of this changes a value computed; it changes how fast the pages of the core's large
grids come and go (docs/memory_and_threads.md has the measurements behind each switch).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import importlib
import threading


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
    every array of 4 MB or more for huge pages; on a virtual machine faulting them in can cost
    more system time than small pages do (measured in docs/memory_and_threads.md). The core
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
    cannot use them; between the stages of :func:`core.analyze` that would keep several bytes a
    voxel resident for nothing, which ``core.budget.CORE_BYTES_PER_VOXEL`` would have to cover.
    Inside :func:`kept_pages` only ``force`` gives them back (the block keeps them on purpose).
    """
    if _TRIM is not None and (force or _KEEP_STATE["depth"] == 0):
        _TRIM(0)


@contextlib.contextmanager
def kept_pages():
    """Within the block, freed arrays stay in the process for the next ones (glibc only):
    large arrays come from the heap instead of fresh mappings, and freed ones are not handed
    back to the system, so that the next stage's arrays reuse pages already faulted in.

    A fresh page costs microseconds to fault in (``bench/bench_pages.py`` measures it), and an
    analysis allocates several times its grid in fresh arrays. When the last of any concurrent blocks leaves,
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
