"""The one pipeline call: world triangles and :class:`Settings` in, an :class:`Extraction` out.

The operator, the command line, the demo and the tests all call :func:`extract` (or step
:func:`extract_stages` to show progress and allow cancelling between stages, or run a
:class:`Job` in a worker thread). Blender data is made by the add-on from the result.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

import numpy as np

from .analysis import workers
from .analysis.parallel import resolve_threads
from .analysis.pipeline import analyze_checked
from .analysis.result import AnalysisResult
from .budget import bytes_per_voxel, suggest_resolution
from .io.ngons import NGons, portal_ngons
from .io.polygons import Polygons, overlay_polygons, portal_polygons
from .settings import Settings
from .voxels.grid import VoxelGrid
from .voxels.mesh import Mesh, clean_mesh
from .voxels.reachable import keep_reachable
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
    portal_polygons, overlay_polygons : :class:`core.io.polygons.Polygons` (world rectangles).
    portal_ngons : :class:`core.io.ngons.NGons`, the portals as simple polygons.
    stats : dict, what a panel, a report or the JSON shows (counts, seconds, memory).
    """

    settings: Settings
    mesh: Mesh = field(repr=False)
    analysis: AnalysisResult = field(repr=False)
    portal_polygons: Polygons = field(repr=False)
    overlay_polygons: Polygons = field(repr=False)
    portal_ngons: NGons = field(repr=False)
    stats: dict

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


def settings_grid(mesh: Mesh, settings: Settings) -> VoxelGrid:
    """Voxelize ``mesh`` as ``settings`` ask, refusing grids over the budget before allocating."""
    s = settings
    resolution = None if s.voxel_size is not None else s.resolution
    bounds = None if s.bounds is None else np.asarray(s.bounds)
    if s.narrowest_opening is not None and s.voxel_size is None:
        lo, hi = mesh_box(mesh) if bounds is None else bounds
        resolution = max(1, suggest_resolution(hi - lo, s.narrowest_opening, voxels_across=3,
                                               padding=s.padding if bounds is None else 0,
                                               max_bytes=s.max_bytes))
    geometry = grid_geometry(mesh, resolution, s.voxel_size, bounds, s.padding)
    grid = voxelize_checked(mesh, *geometry, max_bytes=s.max_bytes, fill=s.fill)
    if s.seeds:
        empty = int((~grid.solid).sum())
        solid = keep_reachable(grid.solid, grid.to_voxel(np.asarray(s.seeds)))
        grid = grid.with_solid(solid, unreachable_voxels=empty - int((~solid).sum()))
    if not grid.solid.any():
        raise ValueError("no scene voxel: the geometry lies outside the bounds")
    if grid.solid.all():
        raise ValueError("the grid has no empty space: every voxel is inside the scene")
    return grid


def extract_stages(vertices, triangles, settings: Settings | None = None):
    """The extraction as a generator: yields ``(stage, fraction_done)`` before each stage and
    returns the :class:`Extraction` (``StopIteration.value``). Stop iterating to cancel."""
    settings = Settings() if settings is None else settings
    t0 = time.perf_counter()
    seconds = {}
    yield "voxelize", 0.0
    t = time.perf_counter()
    threads = resolve_threads(settings.threads)
    sized = (settings.voxel_size, settings.narrowest_opening) != (None, None)  # the resolution unknown yet
    if sized or settings.resolution ** 3 >= workers.MIN_VOXELS:
        workers.warm(threads)  # the analysis' worker processes start while the scene is voxelized
    mesh = clean_mesh(vertices, triangles)
    grid = settings_grid(mesh, settings)
    seconds["voxelize"] = time.perf_counter() - t

    yield "analyze", 0.3
    t = time.perf_counter()
    res = analyze_checked(grid, settings.border, settings.labeling, threads, settings.merge)
    seconds.update({k: float(x) for k, x in res.stats["seconds"].items()})
    seconds["analyze"] = time.perf_counter() - t

    yield "polygons", 0.8
    t = time.perf_counter()
    # Portal meshes take n-gons (one polygon per hole-free planar patch); the overlay keeps the
    # faster rectangles: it is a picture, not geometry anyone samples.
    pp, op, pn = portal_polygons(res), overlay_polygons(res), portal_ngons(res)
    seconds["polygons"] = time.perf_counter() - t
    seconds["total"] = time.perf_counter() - t0
    stats = _stats(settings, mesh, res, pp, op, pn, seconds)
    return Extraction(settings, mesh, res, pp, op, pn, stats)


def _stats(settings, mesh, res, pp, op, pn, seconds) -> dict:
    grid = res.grid
    return {
        "shape": list(grid.shape),
        "voxel_size": grid.voxel_size,
        "voxels": int(grid.solid.size),
        "scene_voxels": int(grid.solid.sum()),
        "regions": len(res.regions),
        "paper_regions": res.stats["paper_regions"],
        # regions with no portal: air sealed inside a hollow object (Fill Solids fills them) or a
        # closed room of its own
        "sealed_regions": sum(1 for r in res.regions if not r.neighbours) if len(res.regions) > 1 else 0,
        "merge": res.merge,
        "portals": len(res.portals),
        "portal_faces": int(sum(p.face_count for p in res.portals)),
        "portal_polygons": len(pp),
        "overlay_polygons": len(op),
        "portal_ngons": len(pn),
        "memory_mb": round(grid.solid.size * bytes_per_voxel() / 2**20, 1),
        "result_mb": round((grid.solid.nbytes + res.nbytes) / 2**20, 1),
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
