"""The light-portal pipeline call: world triangles and :class:`Settings` in, the openings out.

:func:`core.light_portals` measures the openings of an analysis made on a grid square to the
world's axes. A building turned about z is not square to them, and its openings are not found
there (:mod:`core.lights.frame`). :func:`extract_light_portals` finds the building's own frame,
voxelizes and analyses the turned mesh in it with the extraction's settings, measures and snaps
the openings there and turns them back: what the add-on's *Make Light Portals* and the command
line's ``light-portals`` run for a turned scene.
"""

from __future__ import annotations

import numpy as np

from .analysis.parallel import resolve_threads
from .analysis.pipeline import analyze_checked
from .extract import settings_grid
from .lights.frame import turn, turned, wall_frame
from .lights.portals import LightPortals, light_portals
from .settings import Settings
from .voxels.mesh import clean_mesh
from .voxels.raytrace import RayScene


def extract_light_portals(vertices, triangles, settings: Settings | None = None, *, min_size=None, angle=None,
                          rays="auto") -> LightPortals:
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

    Returns
    -------
    LightPortals
        Every rectangle in world units and axes. Its ``axis`` is the normal's axis in the frame
        measured in; ``portals`` and ``regions`` refer to the analysis made there.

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
    if a:
        back = turn(a)
        v = v @ back  # row by row back^T v: the walls onto the axes
        settings = _turned_settings(settings, back)
    grid = settings_grid(clean_mesh(v, triangles), settings)  # as core.extract makes it, without polygons
    res = analyze_checked(grid, "empty", settings.labeling, resolve_threads(settings.threads), 0)
    found = light_portals(res, min_size=min_size, mesh=RayScene(v, triangles, backend=rays))
    return turned(found, a) if a else found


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
