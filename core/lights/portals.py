"""Light portals: one world rectangle per opening of the interior to the world.

A renderer's light portal (Cycles: an area light with ``is_portal``) guides the world's light
through a window or a door. The opening portals of the labeling (Definition 12) say where the
exterior meets the interior, but not where the opening is: the regions' boundary may bulge
into the padding air outside a window, lie inside the room, or split one window into several
portals. So the portals only *find* the openings; each opening is then measured in the grid:

1. The exterior is the empty space of the regions that touch the grid's border (the open
   world around the scene, ``border="empty"``), or ``exterior`` given explicitly.
2. The faces of the portals between an exterior and an interior region (and, separately,
   between two interior regions) are grouped into 26-connected clusters.
3. For each cluster, the opening is its **narrowest cross-section**: over the three axes and
   the slices near the cluster, the 4-connected components of empty pixels of the slice that
   meet the cluster's footprint, not touching the grid's border, with the smallest area.
   A wall's hole is much smaller than the room or the air either side of it.
4. From that slice the tunnel through the wall is followed both ways until the section widens
   (twice the area) or reaches the world; a side that reaches the world is the outside. The
   rectangle is the bounding box of the tunnel's innermost section, on the wall's inner face,
   its normal pointing into the interior.

Every rectangle is in world units: ``origin`` is the min corner of voxel (0, 0, 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import cc3d
import numpy as np

from ..analysis.hierarchy import region_components
from ..rays.triangles import RayScene
from ..voxels.grid import border_values
from .openings import OpeningScene, gather_openings
from .snap import snap_rectangle


@dataclass(frozen=True)
class LightPortal:
    """One opening as a rectangle, world units.

    Attributes
    ----------
    centre : (3,) the rectangle's centre.
    normal : (3,) unit normal; into the interior for an opening to the world, along +axis
        for an interior opening.
    u, v : (3,) half-extent vectors along the two other axes, ``u x v`` along ``normal``.
    area : float, ``4 |u| |v|``.
    axis : int, the axis of ``normal``.
    portals : tuple of int, indices into the analysis' portals that this opening groups.
    regions : (inner, outer) region labels most voxels either side of the opening carry
        (for an interior opening, the -axis side first).
    """

    centre: np.ndarray
    normal: np.ndarray
    u: np.ndarray
    v: np.ndarray
    area: float
    axis: int
    portals: tuple
    regions: tuple

    @property
    def size(self) -> tuple:
        """Full side lengths (2|u|, 2|v|)."""
        return float(2 * np.linalg.norm(self.u)), float(2 * np.linalg.norm(self.v))


@dataclass(frozen=True)
class LightPortals:
    """The openings of a scene, as rectangles.

    Attributes
    ----------
    exterior : tuple of :class:`LightPortal`, the openings between the world and the interior,
        largest first: where a renderer's light portals go.
    interior : tuple of :class:`LightPortal`, openings between two interior rooms.
    exterior_labels : tuple of int, the region labels counted as the world.
    skipped : int, openings smaller than ``min_size``.
    frame : float, the turn about z (radians) of the frame the openings were measured in
        (:func:`core.wall_frame`, :func:`core.extract_light_portals`); 0: the world's axes.
    analysis : the :class:`core.AnalysisResult` (unmerged regions) that ``regions`` and
        ``portals`` refer to, in that frame (:func:`light_portals`); None from
        :func:`light_portals_of_labels`.
    """

    exterior: tuple
    interior: tuple = ()
    exterior_labels: tuple = field(default=(), repr=False)
    skipped: int = 0
    frame: float = 0.0
    analysis: object = field(default=None, repr=False, compare=False)


def _check(labels, solid, origin, voxel_size, min_size):
    lab = np.asarray(labels)
    sol = np.asarray(solid, bool)
    if lab.ndim != 3 or lab.shape != sol.shape:
        raise ValueError(f"labels {lab.shape} and the voxel grid {sol.shape} must be 3-D arrays of the "
                         "same shape (run the analysis on this grid)")
    origin = np.asarray(origin, float).reshape(-1)
    if origin.shape != (3,) or not np.isfinite(origin).all():
        raise ValueError(f"origin must be a finite 3-D point (the grid's min corner); got {origin}")
    if not np.isfinite(voxel_size) or voxel_size <= 0:
        raise ValueError(f"voxel size must be a positive length; got {voxel_size}")
    size = 2.0 * voxel_size if min_size is None else float(min_size)
    if not np.isfinite(size) or size < 0:
        raise ValueError(f"the smallest opening (min_size) must be a length >= 0; got {min_size}")
    return lab, sol, origin, float(voxel_size), size


def _exterior(lab, exterior):
    """(is_ext per label value, explicit outside mask or None)."""
    top = int(lab.max()) + 1
    if exterior is None:
        is_ext = np.zeros(top, bool)
        is_ext[border_values(lab)] = True
        return is_ext, None
    ext = np.asarray(exterior)
    if ext.dtype == np.bool_ and ext.shape == lab.shape:
        mask = ext & (lab > 0)
        is_ext = np.zeros(top, bool)
        is_ext[lab[mask]] = True
        return is_ext, mask
    ids = ext.astype(np.int64).ravel()
    if ids.size and (ids.min() < 1 or ids.max() >= top):
        raise ValueError(f"exterior region labels must be between 1 and {top - 1}; got {sorted(set(ids.tolist()))}")
    is_ext = np.zeros(top, bool)
    is_ext[ids] = True
    return is_ext, is_ext[lab]


def _clusters(shape, portals, chosen):
    """26-connected clusters of the voxels either side of the chosen portals' faces.

    Returns a list of (voxels (n, 3), portal indices).
    """
    if not chosen:
        return []
    mask = np.zeros(shape, bool)
    for i in chosen:
        f = portals[i].faces
        mask[f[:, 0], f[:, 1], f[:, 2]] = True
        step = np.eye(3, dtype=f.dtype)[f[:, 3]]
        hi = f[:, :3] + step
        mask[hi[:, 0], hi[:, 1], hi[:, 2]] = True
    cl = cc3d.connected_components(mask, connectivity=26)
    out = {}
    for i in chosen:
        f = portals[i].faces
        for c in np.unique(cl[f[:, 0], f[:, 1], f[:, 2]]):
            out.setdefault(int(c), set()).add(i)
    vox = np.argwhere(mask)
    ids = cl[mask]
    return [(vox[ids == c], sorted(p)) for c, p in sorted(out.items())]


def _snapped(rays, r, tunnel, face, vs):
    """Rectangle ``r`` snapped to the triangles (:func:`core.lights.snap.snap_rectangle`)."""
    c, half = snap_rectangle(rays, r.axis, r.centre, np.abs(r.u) + np.abs(r.v), tunnel, face, vs)
    u, v = (np.where(w != 0, np.sign(w) * half, 0.0) for w in (r.u, r.v))
    return replace(r, centre=c, u=u, v=v, area=float(4 * np.linalg.norm(u) * np.linalg.norm(v)))


def _ray_scene(mesh):
    if mesh is None or isinstance(mesh, RayScene):
        return mesh
    if isinstance(mesh, tuple) and len(mesh) == 2:
        return RayScene(*mesh)
    if hasattr(mesh, "vertices") and hasattr(mesh, "triangles"):
        return RayScene(mesh.vertices, mesh.triangles)
    raise ValueError("mesh must be the scene's triangles: a core Mesh, a (vertices, triangles) pair "
                     f"or a RayScene; got {type(mesh).__name__}")


def light_portals_of_labels(labels, solid, portals, origin, voxel_size, *, min_size=None,
                            exterior=None, mesh=None) -> LightPortals:
    """One rectangle per opening of the interior to the world, and per opening between rooms.

    Parameters
    ----------
    labels : (nx, ny, nz) int array, the regions (``core.analyze(...).labels``), 0 on S.
    solid : (nx, ny, nz) bool, the scene voxels S the analysis ran on.
    portals : sequence of :class:`core.Portal` of that labeling (``res.portals``).
    origin : (3,) world min corner of voxel (0, 0, 0); ``voxel_size`` its edge (world units).
    min_size : openings whose shorter side is below this (world units) are skipped;
        default two voxels.
    exterior : None (the regions touching the grid's border are the world: ``border="empty"``
        with padding air around the scene), a collection of region labels, or a boolean
        array like ``solid`` that is True in the world outside.
    mesh : None, or the scene's triangles the grid was voxelized from (a core ``Mesh``, a
        ``(vertices, triangles)`` pair or a ``RayScene``): each rectangle is then snapped to
        the surfaces (:mod:`core.lights.snap`: edges and plane where rays in the hole meet the
        jambs and the wall, at most a voxel from the voxel fit).

    Returns
    -------
    LightPortals
        ``exterior``: the openings to the world, largest first, each normal pointing into the
        interior; ``interior``: openings between two interior spaces.

    Notes
    -----
    The portals of Definition 12 locate the openings; the rectangle is the opening's
    narrowest cross-section (module docstring), so it lies in the wall, not where the
    labeling happens to put the regions' boundary. The voxelizer marks a voxel where a surface
    crosses it, so a wall's surface lies inside its boundary voxel: every edge, and the inner
    face, is put at the middle of that voxel (at most half a voxel off for a voxelized mesh;
    on a grid drawn voxel by voxel, as below, exactly half a voxel beyond the hole).

    Examples
    --------
    >>> import numpy as np, core
    >>> solid = np.zeros((14, 14, 14), bool)
    >>> solid[1:13, 1:13, 1:13] = True
    >>> solid[3:11, 3:11, 3:11] = False        # a closed room, walls two voxels thick
    >>> solid[1:3, 5:9, 5:9] = False           # a 4 x 4 voxel window in the wall at x = 1..2
    >>> res = core.analyze(solid, border="empty")
    >>> lp = light_portals_of_labels(res.labels, solid, res.portals, origin=(0, 0, 0), voxel_size=0.5)
    >>> [(r.centre.tolist(), r.normal.tolist(), r.size) for r in lp.exterior]
    [([1.25, 3.5, 3.5], [1.0, 0.0, 0.0], (2.5, 2.5))]
    """
    lab, sol, origin, vs, size = _check(labels, solid, origin, voxel_size, min_size)
    rays = _ray_scene(mesh)
    is_ext, outside = _exterior(lab, exterior)
    ext_int, int_int, centres = [], [], {}
    for i, p in enumerate(portals):
        a, b = (int(r) for r in p.regions)
        if a >= len(is_ext) or b >= len(is_ext):
            raise ValueError(f"portal {i} joins regions {p.regions} that are not in the labels; "
                             "pass the labels and portals of the same analysis")
        (ext_int if is_ext[a] != is_ext[b] else int_int if not is_ext[a] else []).append(i)
        centres[i] = origin + vs * (p.faces[:, :3].mean(0) + 0.5)
    sc = OpeningScene(lab, ~sol & (lab > 0), is_ext, outside, origin, vs, region_components(len(is_ext) - 1, portals))
    found = gather_openings(sc, _clusters(lab.shape, portals, ext_int) + _clusters(lab.shape, portals, int_int),
                    lab.shape, centres)
    out = {"exterior": [], "interior": []}
    skipped = 0
    fits = {}
    for key, (hit, pidx) in sorted(found.items()):
        if hit is None:
            continue
        kind, (centre, normal, u, v), regions, fit = hit
        lp = LightPortal(centre, normal, u, v, float(4 * np.linalg.norm(u) * np.linalg.norm(v)),
                         key[0], tuple(sorted(pidx)), regions)
        if min(lp.size) < size - 1e-9:
            skipped += 1
            continue
        out[kind].append(lp)
        fits[_key(lp)] = fit
    # one rectangle per hole is chosen on the voxel fits (planes on the voxel lattice), then snapped
    ext, inter = _dedupe(out["exterior"], vs, worldward=True), _dedupe(out["interior"], vs)
    if rays is not None:
        ext, inter = ([_snapped(rays, r, *fits[_key(r)], vs) for r in rs] for rs in (ext, inter))
    return LightPortals(tuple(ext), tuple(inter), tuple(int(x) for x in np.flatnonzero(is_ext)), skipped)


def _key(r):
    return tuple(np.concatenate([r.centre, r.u, r.v]).tolist())


def _inside(point, r):
    """Whether ``point`` lies within rectangle ``r`` across its two lateral axes."""
    ext = np.abs(r.u) + np.abs(r.v)
    return all(abs(point[b] - r.centre[b]) <= ext[b] for b in range(3) if b != r.axis)


def _twins(k, r, vs):
    """One hole found twice: one axis, one holding the other's centre, and within two voxels
    of one plane (a tunnel found from two clusters, a wall's hollow that holds its windows) or,
    facing the same way, anywhere along it (a shaft measured at its foot and at its mouth)."""
    if k.axis != r.axis or not (_inside(k.centre, r) or _inside(r.centre, k)):
        return False
    return abs(k.centre[r.axis] - r.centre[r.axis]) <= 2 * vs or np.allclose(k.normal, r.normal)


def _dedupe(rects, vs, worldward=False):
    """One rectangle per hole: of twins, the smaller is kept with the portals of both; with
    ``worldward`` (openings to the world) the one nearest the world (along -normal) first."""
    order = sorted(rects, key=lambda r: ((float(np.dot(r.centre, r.normal)) // vs) if worldward else 0, r.area))
    kept = []
    for r in order:
        twin = next((j for j, k in enumerate(kept) if _twins(k, r, vs)), None)
        if twin is None:
            kept.append(r)
        else:
            k = kept[twin]
            kept[twin] = replace(k, portals=tuple(sorted(set(k.portals) | set(r.portals))))
    return sorted(kept, key=lambda r: -r.area)


def light_portals(result, *, min_size=None, exterior=None, mesh=None) -> LightPortals:
    """The openings of an analysis (:class:`core.AnalysisResult`, best with ``border="empty"``
    and padding air around the scene) as world rectangles: :func:`light_portals_of_labels` on
    the paper's regions (``merge=0``: merged regions can join a room to the air outside its
    window), their portals and the result's grid; with ``mesh`` (the triangles voxelized)
    snapped to the surfaces."""
    if result.merge:
        from ..analysis.pipeline import merge_regions

        result = merge_regions(result, 0)
    g = result.grid
    found = light_portals_of_labels(result.labels, g.solid, result.portals, g.origin, g.voxel_size,
                                    min_size=min_size, exterior=exterior, mesh=mesh)
    return replace(found, analysis=result)
