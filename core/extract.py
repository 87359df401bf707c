"""The add-on's one entry point into the core (no bpy): triangles in, portals and overlays out.

The operator, the command line and the tests all call :func:`extract` (or step
:func:`extract_stages` to show progress and allow cancelling between stages). Blender data is
made elsewhere (:mod:`.objects`), from the :class:`Extraction` this returns.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field, replace

import numpy as np

from . import geometry
from ._core import core

#: Peak bytes per voxel of voxelization + :func:`core.analyze`: the core's measured figure
#: (core/budget.py), so the add-on and the library refuse the same grids.
BYTES_PER_VOXEL = core.budget.bytes_per_voxel()

STAGES = ("voxelize", "analyze", "polygons")


class OpenPortalsError(Exception):
    """A problem with the user's input, worded for the Blender info area."""

class Cancelled(Exception):
    """The user cancelled the run."""


@dataclass(frozen=True)
class Settings:
    """What one extraction needs, in one object (mirrors the scene's property group).

    resolution : voxels along the longest side of the bounds (used when ``voxel_size`` is 0).
    voxel_size : world units; 0 means "from resolution".
    memory_budget_mb : refuse grids whose estimated peak memory exceeds this.
    border : "empty" or "solid", what lies outside the grid (see :func:`core.analyze`).
    labeling : "forest" (Lf, Definition 9, the paper's method) or "opening" (LΩ, Definition 6).
    padding : empty voxels added around the meshes' box (not around an explicit bounds object).
    fill : treat meshes as closed solids and make their inside scene (``core.voxelize(fill=True)``).
    """

    resolution: int = 64
    voxel_size: float = 0.0
    memory_budget_mb: float = 2048.0
    border: str = "empty"
    labeling: str = "forest"
    padding: int = 1
    fill: bool = False

    def __post_init__(self):
        if self.voxel_size < 0 or not math.isfinite(self.voxel_size):
            raise OpenPortalsError(f"Voxel size must be positive, not {self.voxel_size}")
        if self.voxel_size == 0 and not 2 <= int(self.resolution) <= 4096:
            raise OpenPortalsError(f"Resolution must be between 2 and 4096, not {self.resolution}")
        if self.border not in ("empty", "solid"):
            raise OpenPortalsError(f"Border must be 'empty' or 'solid', not {self.border!r}")
        if self.labeling not in ("forest", "opening"):
            raise OpenPortalsError(f"Labeling must be 'forest' or 'opening', not {self.labeling!r}")
        if self.memory_budget_mb <= 0:
            raise OpenPortalsError("The memory budget must be positive")


@dataclass(frozen=True)
class Grid:
    """A voxel grid in the world: ``solid`` (nx, ny, nz), ``origin`` = world min corner of
    voxel (0, 0, 0), cubic voxels of side ``voxel_size``."""

    solid: np.ndarray = field(repr=False)
    origin: np.ndarray
    voxel_size: float

    @property
    def shape(self):
        return tuple(int(n) for n in self.solid.shape)

    def to_world(self, ijk):
        """World position of voxel centres."""
        return self.origin + (np.asarray(ijk, np.float64) + 0.5) * self.voxel_size

    def to_voxel(self, xyz):
        """Integer voxel indices containing world points (may be outside the grid)."""
        return np.floor((np.asarray(xyz, np.float64) - self.origin) / self.voxel_size).astype(np.int64)


@dataclass(frozen=True)
class Extraction:
    """The result of :func:`extract`: grid, analysis, the labeling used, and polygons."""

    grid: Grid
    analysis: object = field(repr=False)
    labels: np.ndarray = field(repr=False)
    portals: tuple = field(repr=False)
    regions: tuple = field(repr=False)
    portal_polygons: geometry.Polygons = field(repr=False)
    overlay_polygons: geometry.Polygons = field(repr=False)
    settings: Settings
    stats: dict
    portal_ngons: geometry.NGons = field(default=None, repr=False)
    overlay_ngons: geometry.NGons = field(default=None, repr=False)


def clean_triangles(vertices, triangles):
    """Drop non-finite vertices and zero-area triangles; raise if nothing is left."""
    v = np.asarray(vertices, np.float64).reshape(-1, 3)
    t = np.asarray(triangles, np.int64).reshape(-1, 3)
    if len(t) == 0:
        raise OpenPortalsError("The meshes have no faces to voxelize")
    ok = np.isfinite(v).all(1)
    t = t[ok[t].all(1)]
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    area2 = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    ext = float(np.ptp(v[ok], axis=0).max()) if ok.any() else 0.0
    t = t[area2 > (ext * 1e-9) ** 2]
    if len(t) == 0:
        raise OpenPortalsError("All faces of the meshes are degenerate (zero area or not finite)")
    return v, t


def grid_plan(lo, hi, settings: Settings):
    """Voxel size, origin and shape of the grid covering ``[lo, hi]`` (world units)."""
    lo = np.asarray(lo, np.float64)
    hi = np.asarray(hi, np.float64)
    ext = hi - lo
    if settings.voxel_size > 0:
        vs = float(settings.voxel_size)
    else:
        if ext.max() <= 0:
            raise OpenPortalsError("The geometry has no extent (a single point)")
        vs = float(ext.max()) / int(settings.resolution)
    inner = np.maximum(np.ceil(ext / vs - 1e-9), 1).astype(np.int64)
    shape = inner + 2 * settings.padding
    origin = lo - settings.padding * vs - (inner * vs - ext) / 2
    return vs, origin, tuple(int(n) for n in shape)


def check_budget(shape, settings: Settings):
    """Raise :class:`OpenPortalsError` when a grid of ``shape`` would exceed the budget."""
    need = float(np.prod(shape, dtype=np.float64)) * BYTES_PER_VOXEL / 2**20
    if need > settings.memory_budget_mb:
        raise OpenPortalsError(
            f"A {shape[0]}x{shape[1]}x{shape[2]} grid needs about {need:.0f} MB, over the memory "
            f"budget of {settings.memory_budget_mb:.0f} MB: lower the resolution or raise the budget")
    return need


def voxelize(vertices, triangles, settings: Settings, bounds=None) -> Grid:
    """Voxelize cleaned triangles with :func:`core.voxelize` within ``bounds`` ((lo, hi) world;
    default: their box plus ``padding``), refusing grids over the memory budget first."""
    v, t = vertices, triangles
    if bounds is None:
        used = v[np.unique(t)]
        lo, hi = used.min(0), used.max(0)
    else:
        lo, hi = (np.asarray(x, np.float64) for x in bounds)
        if np.any(hi <= lo):
            raise OpenPortalsError("The bounds object has no volume")
    _, _, shape = grid_plan(lo, hi, settings)
    check_budget(shape, settings)  # before anything large is allocated
    size = {"voxel_size": settings.voxel_size} if settings.voxel_size > 0 else {"resolution": int(settings.resolution)}
    try:
        g = core.voxelize(v, t, bounds=None if bounds is None else np.stack([lo, hi]), padding=settings.padding,
                          max_voxels=int(settings.memory_budget_mb * 2**20 / BYTES_PER_VOXEL), fill=settings.fill,
                          **size)
    except (ValueError, MemoryError) as exc:
        raise OpenPortalsError(f"Voxelization failed: {exc}") from exc
    return Grid(np.asarray(g.solid, bool), np.asarray(g.origin, np.float64), float(g.voxel_size))


def extract_stages(vertices, triangles, settings: Settings = Settings(), bounds=None, seeds=None):
    """The extraction as a generator: yields ``(stage, fraction_done)`` before each stage and
    returns the :class:`Extraction` (``StopIteration.value``). Stop iterating to cancel.

    seeds : optional (k, 3) world points; when given, empty space no seed reaches (sealed
    cavities, the inside of closed objects, the outside of a closed building) becomes scene
    (:func:`core.keep_reachable`) before the analysis.
    """
    t0 = time.perf_counter()
    seconds = {}
    yield "voxelize", 0.0
    t = time.perf_counter()
    v, tri = clean_triangles(vertices, triangles)
    grid = voxelize(v, tri, settings, bounds)
    if seeds is not None and len(seeds):
        try:
            solid = core.keep_reachable(grid.solid, grid.to_voxel(np.asarray(seeds, np.float64).reshape(-1, 3)))
        except ValueError as exc:
            raise OpenPortalsError(f"Reachable space: {exc}") from exc
        grid = Grid(solid, grid.origin, grid.voxel_size)
    seconds["voxelize"] = time.perf_counter() - t
    if not grid.solid.any():
        raise OpenPortalsError("No scene voxel: the geometry lies outside the bounds")
    if grid.solid.all():
        raise OpenPortalsError("The grid has no empty space: every voxel is inside the scene")

    yield "analyze", 0.3
    t = time.perf_counter()
    res = core.analyze(grid.solid, border=settings.border)
    seconds.update({k: float(x) for k, x in res.stats["seconds"].items()})
    if settings.labeling == "forest":
        labels, portals, regions = res.labels, res.portals, res.regions
    else:
        labels = res.opening_labels
        portals = core.extract_portals(labels)
        regions = core.region_graph(labels, portals, labels, res.opening)
    seconds["analyze"] = time.perf_counter() - t

    yield "polygons", 0.8
    t = time.perf_counter()
    pp = geometry.portal_polygons(portals, grid.origin, grid.voxel_size)
    op = geometry.overlay_polygons(grid.solid, labels, grid.origin, grid.voxel_size)
    # Portal meshes in Blender take n-gons: one simple polygon per hole-free planar patch (the
    # overlay keeps the faster rectangles: it is a picture, not geometry anyone samples).
    pn = geometry.portal_ngons(portals, grid.origin, grid.voxel_size)
    on = None
    seconds["polygons"] = time.perf_counter() - t
    seconds["total"] = time.perf_counter() - t0

    stats = {
        "shape": list(grid.shape),
        "voxel_size": grid.voxel_size,
        "voxels": int(grid.solid.size),
        "scene_voxels": int(grid.solid.sum()),
        "regions": len(regions),
        "portals": len(portals),
        "portal_faces": int(sum(p.face_count for p in portals)),
        "portal_polygons": len(pp),
        "overlay_polygons": len(op),
        "portal_ngons": len(pn),
        "memory_mb": round(grid.solid.size * BYTES_PER_VOXEL / 2**20, 1),
        "result_mb": round((grid.solid.nbytes + res.nbytes) / 2**20, 1),
        "seconds": {k: round(x, 4) for k, x in seconds.items()},
        "triangles": int(len(tri)),
        "fill": settings.fill,
        "reachable_from": 0 if seeds is None else int(len(seeds)),
        "labeling": settings.labeling,
        "border": settings.border,
    }
    return Extraction(grid, res, labels, portals, regions, pp, op, settings, stats, pn, on)


def extract(vertices, triangles, settings: Settings = Settings(), bounds=None, progress=None,
            cancelled=None, seeds=None) -> Extraction:
    """Run :func:`extract_stages` to the end.

    progress : optional callable ``(stage, fraction)``; cancelled : optional callable returning
    True to stop (checked between stages; raises :class:`Cancelled`).
    """
    gen = extract_stages(vertices, triangles, settings, bounds, seeds)
    try:
        while True:
            stage, frac = next(gen)
            if cancelled is not None and cancelled():
                gen.close()
                raise Cancelled()
            if progress is not None:
                progress(stage, frac)
    except StopIteration as stop:
        return stop.value


class Job:
    """:func:`extract` in a worker thread, for the modal operator: poll it from a timer,
    cancel it between stages. The thread never touches Blender data."""

    def __init__(self, vertices, triangles, settings: Settings = Settings(), bounds=None, seeds=None):
        self.stage, self.fraction = "start", 0.0
        self.result, self.error = None, None
        self._cancel = False
        self._thread = threading.Thread(target=self._work, name="openportals-extract", daemon=True,
                                        args=(vertices, triangles, settings, bounds, seeds))
        self._thread.start()

    def _work(self, v, t, settings, bounds, seeds):
        try:
            result = extract(v, t, settings, bounds, progress=self._progress,
                             cancelled=lambda: self._cancel, seeds=seeds)
            if not self._cancel:
                self.result = result
        except Cancelled:
            pass
        except Exception as exc:  # noqa: BLE001 - handed to the main thread, reported there
            self.error = exc

    def _progress(self, stage, fraction):
        self.stage, self.fraction = stage, fraction

    @property
    def done(self) -> bool:
        return not self._thread.is_alive()

    def cancel(self):
        """Stop at the next stage boundary; the result, if any, is dropped."""
        self._cancel = True
        self.result = None

    def wait(self, timeout=None):
        self._thread.join(timeout)
        return self.done


def with_overrides(settings: Settings, **kw) -> Settings:
    """A copy of ``settings`` with the non-None keywords replaced."""
    return replace(settings, **{k: x for k, x in kw.items() if x is not None})
