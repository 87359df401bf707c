"""The one pipeline call: world triangles and :class:`Settings` in, an :class:`Extraction` out.

The operator, the command line, the demo and the tests all call :func:`extract` (or step
:func:`extract_stages` to show progress and allow cancelling between stages, or run a
:class:`Job` in a worker thread). Blender data is made by the add-on from the result.
"""

from __future__ import annotations

import hashlib
import math
import threading
import time
from dataclasses import dataclass, field, replace
from types import SimpleNamespace

import numpy as np

from ._runtime import workers
from ._runtime.threads import resolve_threads
from .analysis.hierarchy import cut_hierarchy
from .analysis.pipeline import analyze, merge_regions
from .analysis.result import AnalysisResult
from .budget import expected_bytes, suggest_resolution
from .io.ngons import NGons, portal_ngons
from .io.polygons import Polygons, overlay_polygons
from .settings import Settings
from .voxels.grid import VoxelGrid
from .voxels.mesh import Mesh, clean_mesh
from .voxels.reachable import keep_reachable, keep_space
from .voxels.voxelize import grid_geometry, mesh_box, voxelize_checked

STAGES = ("voxelize", "analyze", "polygons")


class Cancelled(Exception):
    """The user cancelled the run."""


@dataclass(frozen=True)
class Extraction:
    """The result of :func:`extract`: the grid, the analysis, and the polygons to show or export.

    Attributes
    ----------
    settings : the :class:`Settings` of the run.
    mesh : the :class:`core.voxels.mesh.Mesh` after the triangle policy (what was skipped).
    analysis : :class:`core.AnalysisResult`; its ``grid`` is the voxel grid analysed.
    portal_ngons : :class:`core.io.ngons.NGons`, the portals as simple polygons, world units:
        the one portal geometry of every export (PLY, JSON, glTF, USD) and of the Blender objects.
    overlay_polygons : :class:`core.io.polygons.Polygons`, the region overlay's world rectangles:
        those of the paper's regions, ``group`` the region of the chosen level, so that a re-cut
        (:meth:`with_merge`) only renumbers them.
    stats : dict, what a panel, a report or the JSON shows (counts, seconds, memory).
    leaf_overlay : the overlay of the paper's regions (``group`` their label), which
        :meth:`with_merge` regroups.
    ngon_cache : each portal's n-gons by its faces, shared with the re-cuts: a portal that
        two levels share is traced once.
    """

    settings: Settings
    mesh: Mesh = field(repr=False)
    analysis: AnalysisResult = field(repr=False)
    portal_ngons: NGons = field(repr=False)
    overlay_polygons: Polygons = field(repr=False)
    stats: dict
    leaf_overlay: Polygons | None = field(default=None, repr=False)
    ngon_cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def grid(self) -> VoxelGrid:
        return self.analysis.grid

    @property
    def labels(self) -> np.ndarray:
        return self.analysis.labels

    @property
    def portals(self) -> tuple:
        return self.analysis.portals

    @property
    def regions(self) -> tuple:
        return self.analysis.regions

    def with_merge(self, merge: float) -> "Extraction":
        """The same run cut at another level of the region hierarchy: no voxelizing, no
        analysis, only :func:`core.merge_regions` and the polygons. Equal, in labels, portals,
        regions and polygons, to :func:`extract` with ``settings.replace(merge=merge)``.

        Examples
        --------
        >>> import numpy as np, core
        >>> from core.scenes.samples import box
        >>> v, t = box((0, 0, 0), (4, 1, 1))
        >>> ex = core.extract(v, t, core.Settings(resolution=16))
        >>> ex.with_merge(0).stats["regions"] == core.extract(v, t, ex.settings.replace(merge=0)).stats["regions"]
        True
        """
        t0 = time.perf_counter()
        res = merge_regions(self.analysis, merge)
        seconds = dict(self.stats["seconds"], merge=res.stats["seconds"]["merge"])
        t = time.perf_counter()
        leaf = self.leaf_overlay if self.leaf_overlay is not None else leaf_overlay(res)
        op, pn = regrouped_overlay(leaf, res), cached_portal_ngons(res, self.ngon_cache)
        seconds["polygons"] = time.perf_counter() - t
        seconds["recut"] = time.perf_counter() - t0
        settings = self.settings.replace(merge=res.merge)
        stats = dict(self.stats, **_level_stats(res, pn, op), seconds={k: round(x, 4) for k, x in seconds.items()})
        return Extraction(settings, self.mesh, res, pn, op, stats, leaf, self.ngon_cache)


def cached_portal_ngons(res: AnalysisResult, cache: dict) -> NGons:
    """:func:`core.io.ngons.portal_ngons`, each portal looked up in ``cache`` by its faces
    first and the others traced together (``group``: the portal's index, as there; polygons
    portal by portal)."""
    if not res.portals:
        return portal_ngons(res)
    keys = [hashlib.blake2b(p.faces.tobytes(), digest_size=16).digest() for p in res.portals]
    new = [i for i, k in enumerate(keys) if k not in cache]
    if new:
        traced = portal_ngons(SimpleNamespace(portals=tuple(res.portals[i] for i in new), origin=res.origin,
                                              voxel_size=res.voxel_size))
        for g, part in enumerate(_split_ngons(traced, len(new))):
            cache[keys[new[g]]] = part
    parts = [replace(cache[k], group=np.full(len(cache[k]), i, np.int32)) for i, k in enumerate(keys)]
    return NGons(*(np.concatenate([getattr(g, f) for g in parts])
                   for f in ("vertices", "sizes", "axis", "normal", "group", "area")))


def _split_ngons(ng: NGons, groups: int) -> list:
    """``ng``'s polygons of each group 0..groups-1, in their order, as separate NGons."""
    start = np.concatenate([[0], np.cumsum(ng.sizes)])
    out = []
    for g in range(groups):
        sel = np.flatnonzero(ng.group == g)
        corners = np.concatenate([np.arange(start[i], start[i + 1]) for i in sel]) if len(sel) else []
        out.append(NGons(ng.vertices[np.asarray(corners, np.int64)], ng.sizes[sel], ng.axis[sel], ng.normal[sel],
                         ng.group[sel], ng.area[sel]))
    return out


def leaf_overlay(res: AnalysisResult, threads: int = 1) -> Polygons:
    """The overlay rectangles of the paper's regions (``group``: their label)."""
    return overlay_polygons(SimpleNamespace(grid=res.grid, labels=res.paper_labels, origin=res.origin,
                                            voxel_size=res.voxel_size), threads)


def _polygons(res: AnalysisResult, threads: int, cache: dict):
    """The paper's regions' overlay and the portals' n-gons, side by side where there are threads:
    the overlay's NumPy passes (on the pool, releasing the GIL) while the n-gons' tracing (Python)
    runs here."""
    if threads <= 1:
        return leaf_overlay(res), cached_portal_ngons(res, cache)
    done = {}

    def overlay():
        try:
            done["leaf"] = leaf_overlay(res, threads)
        except BaseException as exc:  # noqa: BLE001 - raised again in the caller's thread
            done["error"] = exc

    worker = threading.Thread(target=overlay, name="openportals-overlay")
    worker.start()
    try:
        pn = cached_portal_ngons(res, cache)
    finally:
        worker.join()
    if "error" in done:
        raise done["error"]
    return done["leaf"], pn


def regrouped_overlay(leaf: Polygons, res: AnalysisResult) -> Polygons:
    """``leaf``'s rectangles, each in the region of ``res``'s level its leaf lies in."""
    if res.merge == 0:
        return leaf
    return replace(leaf, group=cut_hierarchy(res.hierarchy, res.merge)[leaf.group].astype(leaf.group.dtype))


def settings_grid(mesh: Mesh, settings: Settings, counted: bool = False, geometry=None) -> VoxelGrid:
    """Voxelize ``mesh`` as ``settings`` ask, refusing grids over the budget before allocating.

    ``counted``: model only the space that counts (``settings.space``, as :func:`extract`
    does); else only the seeds' spaces, where seeds are given. ``geometry``:
    :func:`settings_geometry`'s, where the caller has it already."""
    s = settings
    grid = voxelize_checked(mesh, geometry or settings_geometry(mesh, s), max_bytes=s.max_bytes, fill=s.fill)
    seeds = grid.to_voxel(np.asarray(s.seeds)) if s.seeds else None
    if counted and s.space == "reachable" and grid.solid.any() and not grid.solid.all():
        solid, voxels, spaces = keep_space(grid.solid, seeds, s.border)
        grid = grid.with_solid(solid, unreachable_voxels=voxels, sealed_spaces=spaces)
    elif seeds is not None:
        empty = int((~grid.solid).sum())
        solid = keep_reachable(grid.solid, seeds)
        grid = grid.with_solid(solid, unreachable_voxels=empty - int((~solid).sum()))
    if not grid.solid.any():
        raise ValueError("no scene voxel: the geometry lies outside the bounds")
    if grid.solid.all():
        raise ValueError("the grid has no empty space: every voxel is inside the scene")
    return grid


def settings_geometry(mesh: Mesh, settings: Settings) -> tuple:
    """The grid's frame as ``settings`` ask (:func:`core.voxels.voxelize.grid_geometry`'s
    ``(origin, voxel_size, shape, asked, extent, padding)``), before anything is allocated."""
    s = settings
    resolution = None if s.voxel_size is not None else s.resolution
    bounds = None if s.bounds is None else np.asarray(s.bounds)
    if s.narrowest_opening is not None and s.voxel_size is None:
        lo, hi = mesh_box(mesh) if bounds is None else bounds
        resolution = max(1, suggest_resolution(hi - lo, s.narrowest_opening, voxels_across=3,
                                               padding=s.padding if bounds is None else 0,
                                               max_bytes=s.max_bytes))
    return grid_geometry(mesh, resolution, s.voxel_size, bounds, s.padding)


def extract_stages(vertices, triangles, settings: Settings | None = None):
    """The extraction as a generator: yields ``(stage, fraction_done)`` before each stage and
    returns the :class:`Extraction` (``StopIteration.value``). Stop iterating to cancel."""
    settings = Settings() if settings is None else settings
    t0 = time.perf_counter()
    seconds = {}
    yield "voxelize", 0.0
    t = time.perf_counter()
    threads = resolve_threads(settings.threads)
    mesh = clean_mesh(vertices, triangles)
    geometry = settings_geometry(mesh, settings)
    if math.prod(geometry[2]) >= workers.MIN_VOXELS:  # the fitted grid's size, as the analysis decides
        workers.warm(threads)  # its worker processes start while the scene is voxelized
    grid = settings_grid(mesh, settings, counted=True, geometry=geometry)
    seconds["voxelize"] = time.perf_counter() - t

    yield "analyze", 0.3
    t = time.perf_counter()
    res = analyze(grid, settings.border, merge=settings.merge, labeling=settings.labeling,
                  max_bytes=settings.max_bytes, threads=threads)
    seconds.update({k: float(x) for k, x in res.stats["seconds"].items()})
    seconds["analyze"] = time.perf_counter() - t

    yield "polygons", 0.8
    t = time.perf_counter()
    # The portals as n-gons (one polygon per hole-free planar patch), for every export and object;
    # the overlay keeps the faster rectangles: it is a picture, not geometry anyone samples.
    cache = {}
    leaf, pn = _polygons(res, threads, cache)
    op = regrouped_overlay(leaf, res)
    seconds["polygons"] = time.perf_counter() - t
    seconds["total"] = time.perf_counter() - t0
    stats = _stats(settings, mesh, res, pn, op, seconds)
    return Extraction(settings, mesh, res, pn, op, stats, leaf, cache)


def _stats(settings, mesh, res, pn, op, seconds) -> dict:
    grid = res.grid
    return {
        "shape": list(grid.shape),
        "voxel_size": grid.voxel_size,
        "voxels": int(grid.solid.size),
        "scene_voxels": int(grid.solid.sum()),
        "paper_regions": res.stats["paper_regions"],
        # the empty spaces left out as sealed (space="reachable": not the camera's, the
        # lights' or the largest) and their voxels
        "sealed": {"spaces": grid.sealed_spaces, "voxels": grid.unreachable_voxels},
        "space": settings.space,
        # what the run is expected to add to the peak memory (the budget's bound is larger)
        "memory_mb": round(expected_bytes(grid.solid.size, int(grid.solid.size - grid.solid.sum()),
                                          res.stats.get("processes", 0)) / 2**20, 1),
        "seconds": {k: round(x, 4) for k, x in seconds.items()},
        "triangles": int(len(mesh.triangles)),
        "skipped_triangles": mesh.skipped,
        "non_finite_triangles": mesh.non_finite,
        "skipped": mesh.skipped_message(),
        "fill": settings.fill,
        "filled_voxels": grid.filled_voxels,
        "reachable_from": 0 if settings.seeds is None else len(settings.seeds),
        "unreachable_voxels": grid.unreachable_voxels,
        "labeling": settings.labeling,
        "border": settings.border,
        "reassigned_voxels": res.stats["reassigned_voxels"],
        "threads": res.stats["threads"],
        "processes": res.stats.get("processes", 0),
        **_level_stats(res, pn, op),
    }


def _level_stats(res, pn, op) -> dict:
    """The stats that change with the level of the region hierarchy."""
    return {
        "regions": len(res.regions),
        # regions with no portal: a closed room of its own among the spaces modelled (with
        # space="all", also the air sealed inside hollow objects: Fill Solids fills them)
        "sealed_regions": sum(1 for r in res.regions if not r.neighbours) if len(res.regions) > 1 else 0,
        "merge": res.merge,
        "portals": len(res.portals),
        "portal_faces": int(sum(p.face_count for p in res.portals)),
        "portal_polygons": len(pn),
        "overlay_polygons": len(op),
        "result_mb": round((res.grid.solid.nbytes + res.nbytes) / 2**20, 1),
    }


def extract(vertices, triangles, settings: Settings | None = None, progress=None, cancelled=None) -> Extraction:
    """Voxelize world triangles, analyse the grid, and make the portal and overlay polygons.

    Parameters
    ----------
    vertices : (n, 3) world positions; triangles : (m, 3) vertex indices (the triangle policy
        of :func:`core.voxels.mesh.clean_mesh` applies: what is skipped is counted in ``stats``).
    settings : :class:`Settings`, checked where it was made (default ``Settings()``).
    progress : optional callable ``(stage, fraction)``.
    cancelled : optional callable returning True to stop (checked between stages; raises
        :class:`Cancelled`).

    Returns
    -------
    Extraction

    Raises
    ------
    ValueError with a message for the user (bad mesh, over the memory budget, no empty space).
    """
    gen = extract_stages(vertices, triangles, settings)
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
    """:func:`extract` in a worker thread, for a modal operator: poll it from a timer, cancel it
    between stages. The thread touches nothing but its inputs."""

    def __init__(self, vertices, triangles, settings: Settings | None = None):
        self.stage, self.fraction = "start", 0.0
        self.result, self.error = None, None
        self._cancel = False
        self._thread = threading.Thread(target=self._work, name="openportals-extract", daemon=True,
                                        args=(vertices, triangles, settings))
        self._thread.start()

    def _work(self, v, t, settings):
        try:
            result = extract(v, t, settings, progress=self._progress, cancelled=lambda: self._cancel)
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
