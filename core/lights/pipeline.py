"""The light-portal pipeline call: world triangles and :class:`Settings` in, the openings out.

:func:`core.light_portals` measures the openings of an analysis made on a grid square to the
world's axes. A building turned about z is not square to them, and its openings are not found
there (:mod:`core.lights.frame`). :func:`extract_light_portals` finds the building's own frame,
voxelizes and analyses the turned mesh in it with the extraction's settings, measures and snaps
the openings there and turns them back. A wall turned on its own (a bay, an apse's facet, a
roof's slope) is not square to that frame either: each opening whose surroundings are not square
to it is measured again in its own frame (:func:`core.lights.frame.local_frame`), one analysis per
frame. It is what the add-on's *Make Light Portals*, the command line's ``light-portals`` and
the tests run, turned or not.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..analysis.pipeline import analyze, merge_regions
from ..extract import settings_grid
from ..rays.triangles import RayScene
from ..settings import Settings
from ..voxels.mesh import clean_mesh
from .frame import framed, is_square, local_frame, turn, turned, wall_frame
from .portals import LightPortals, light_portals

MAX_FRAMES = 8  # own frames analysed at most per scene


def extract_light_portals(vertices, triangles, settings: Settings | None = None, *, min_size=None, angle=None,
                          rays="auto", analysis=None) -> LightPortals:
    """The openings of a scene to the world, as light-portal rectangles in world units.

    Parameters
    ----------
    vertices, triangles : the scene's triangle mesh, world space.
    settings : :class:`Settings` of the grid and analysis (default ``Settings()``); the border
        is taken as ``"empty"`` (the world around the scene) and the regions unmerged. In a
        turned frame the resolution counts along the turned mesh's box, ``bounds`` is the box
        around the turned corners of the given one, and ``seeds`` are turned with the mesh.
    min_size : as :func:`core.light_portals`.
    angle : None (the building's frame, :func:`core.wall_frame`), or the turn about z
        (radians) to measure in; 0 for the world's axes.
    rays : the :class:`core.RayScene` backend that snaps the rectangles (``"auto"``, or an
        engine factory such as the add-on's Blender BVH tree).
    analysis : None, or a callable returning ``(AnalysisResult, RayScene)`` of this scene on
        the world's axes (the add-on's remembered extraction), used instead of a new analysis
        when the frame measured in is the world's axes.

    Returns
    -------
    LightPortals
        Every rectangle in world units and axes. Its ``axis`` is the normal's axis in the frame
        measured in; ``portals`` and ``regions`` refer to the analysis made there (for an
        opening measured in its own wall's frame, that frame's analysis).

    Examples
    --------
    >>> import numpy as np
    >>> from core.scenes import daylit as sd
    >>> s = sd.daylit()
    >>> v = s.vertices @ turn(np.radians(30)).T            # the house turned 30 degrees
    >>> lp = extract_light_portals(v, s.triangles, Settings(resolution=96))
    >>> len(lp.exterior), round(float(np.degrees(wall_frame(v, s.triangles))), 6)
    (4, 30.0)
    """
    settings = (settings or Settings()).replace(border="empty", merge=0)
    v = np.asarray(vertices, dtype=np.float64)
    a = wall_frame(v, triangles) if angle is None else float(angle)
    if not a and analysis is not None:
        res, mesh = analysis()
    else:
        if a:
            back = turn(a)
            v = v @ back  # row by row back^T v: the walls onto the axes
            settings = _turned_settings(settings, back)
        res, mesh = _analysis(v, triangles, settings), RayScene(v, triangles, backend=rays)
    if res.merge:
        res = merge_regions(res, 0)
    found = light_portals(res, min_size=min_size, mesh=mesh)
    found = _in_own_frames(found, res, mesh, (v, triangles, settings), min_size, rays)
    return turned(found, a) if a else found


def _analysis(v, triangles, settings):
    grid = settings_grid(clean_mesh(v, triangles), settings)  # as core.extract makes it, without polygons
    return analyze(grid, "empty", merge=0, labeling=settings.labeling, max_bytes=settings.max_bytes,
                   threads=settings.threads)


def _groups(found, res):
    """Where openings to the world are: (centre, radius, index into ``found.exterior`` or None)
    per rectangle found, and per portal between the world and the interior that none of them holds."""
    vs, origin = res.grid.voxel_size, res.grid.origin
    out = [(r.centre, 0.6 * max(r.size) + 3 * vs, k) for k, r in enumerate(found.exterior)]
    held = {p for r in found.exterior for p in r.portals}
    world = set(found.exterior_labels)
    for i, p in enumerate(res.portals):
        a, b = (int(x) in world for x in p.regions)
        if a != b and i not in held:
            f = p.faces[:, :3]
            out.append((origin + vs * (f.mean(0) + 0.5), 0.6 * vs * float(np.ptp(f, axis=0).max()) + 3 * vs, None))
    return out


def _in_own_frames(found, res, mesh, scene, min_size, rays):
    """``found`` with every opening whose surroundings are not square to the grid (a wall turned
    on its own, a roof's slope) measured again in their own frame (:func:`core.lights.frame.local_frame`).

    ``scene``: (vertices, triangles, settings) of the frame ``found`` was measured in. Each
    frame is analysed once, for all the openings in it; an opening not found there keeps its
    rectangle, and one found anew is added unless it is one already there. At most
    :data:`MAX_FRAMES` frames, those of the most openings, are analysed.
    """
    v, triangles, settings = scene
    c = v[np.asarray(triangles)]
    normals = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1), 1e-300)[:, None]
    frames = []  # [rotation, group indices]
    groups = _groups(found, res)
    for g, (centre, radius, _) in enumerate(groups):
        rot = local_frame(mesh, normals, centre, radius)
        if rot is None or is_square(rot):
            continue
        same = next((f for f in frames if is_square(rot @ f[0].T)), None)
        if same is None:
            frames.append([rot, [g]])
        else:
            same[1].append(g)
    if not frames:
        return found
    ext = list(found.exterior)
    # each frame costs an analysis: on a scene of many odd surfaces only those of the most openings
    for rot, members in sorted(frames, key=lambda f: -len(f[1]))[:MAX_FRAMES]:
        there = framed(_measured_in(rot, v, triangles, settings, min_size, rays), rot.T).exterior
        for g in members:
            centre, radius, k = groups[g]
            near = [r for r in there if np.linalg.norm(r.centre - centre) <= radius]
            if not near:
                continue
            best = min(near, key=lambda r: float(np.linalg.norm(r.centre - centre)))
            if k is not None:
                ext[k] = best
            elif not any(_same_opening(best, r) for r in ext):
                ext.append(best)
    return replace(found, exterior=tuple(sorted(ext, key=lambda r: -r.area)))


def _measured_in(rot, v, triangles, settings, min_size, rays):
    """The openings of the mesh in the frame whose axes are the rows of ``rot``, in that frame."""
    w = v @ rot.T
    res = _analysis(w, triangles, _turned_settings(settings, rot.T))
    return light_portals(res, min_size=min_size, mesh=RayScene(w, triangles, backend=rays))


def _same_opening(a, b):
    """Whether two rectangles are one opening: each centre within half the other's shorter side."""
    return float(np.linalg.norm(a.centre - b.centre)) <= 0.5 * min(min(a.size), min(b.size))


def _turned_settings(settings: Settings, back) -> Settings:
    """``settings`` for the frame turned by ``back``: bounds around the turned box, seeds turned."""
    changes = {}
    if settings.bounds is not None:
        lo, hi = (np.asarray(b) for b in settings.bounds)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        c = corners @ back
        changes["bounds"] = (tuple(c.min(0)), tuple(c.max(0)))
    if settings.seeds:
        changes["seeds"] = tuple(map(tuple, (np.asarray(settings.seeds) @ back).tolist()))
    return settings.replace(**changes) if changes else settings
