"""Leak-free voxelization of a triangle mesh, and the reachable empty space.

The first stage: world-space triangles in, a boolean grid ``solid[x, y, z]`` out (True =
scene voxel, the paper's S), such that no 6-connected path of empty voxels crosses a surface.

Method: three-axis ray casting through voxel centres, keeping every hit. The rays along one
axis pass through the centres of a whole plane of voxels, so casting them is a 2-D
rasterization: each triangle, projected along the axis, is tested against the lattice of
voxel centres inside its bounding box, and the voxel that holds the hit depth is marked.
The point-in-triangle test is watertight: each edge function is evaluated from the edge's
two end points taken in a canonical (lexicographic) order, so two triangles that share an
edge compute the bit-identical value at a lattice point and a point on the edge is claimed
by exactly one of them (the tie rule of rasterizers). See docs/voxelize.md for the proof of
6-separation and the trade-offs measured against an exact triangle-box overlap.
"""

from __future__ import annotations

import math

import numpy as np

from ..budget import check as check_budget
from ..budget import grid_shape
from .grid import VoxelGrid
from .mesh import clean_mesh, corner_columns

# Candidate (triangle, lattice point) pairs tested in one vectorized block: bounds the
# voxelizer's transient memory to about 100 bytes x this, whatever the mesh.
_CANDIDATES_PER_BLOCK = 1 << 20


def voxelize(vertices, triangles, *, resolution=None, voxel_size=None, bounds=None, padding=1,
             max_bytes=None, fill=False) -> VoxelGrid:
    """Voxelize a triangle mesh so that no 6-connected path of empty voxels crosses a surface.

    Parameters
    ----------
    vertices : (n, 3) float array, world space.
    triangles : (m, 3) int array of vertex indices. Zero-area triangles and triangles with a
        NaN or infinite corner are skipped and counted (``skipped_triangles``, the triangle
        policy of :func:`core.voxels.mesh.clean_mesh`); open surfaces, one-triangle-thick walls,
        duplicate and non-manifold faces are all fine.
    resolution : int, optional
        Voxels along the longest side of the bounds (before padding). Give this or ``voxel_size``.
    voxel_size : float, optional
        Edge length of the cubic voxels, world units.
    bounds : (2, 3) floats, optional
        World min and max corners of the region to model (a room, say); triangles outside
        are ignored. Default: the triangles' bounding box plus ``padding`` voxels on each side.
    padding : int
        Empty voxels added around the default bounds (not around explicit ``bounds``).
    max_bytes : int, optional
        Refuse, before allocating, grids whose voxelizing and analysis would need more bytes
        than this (:func:`core.budget.check`). Default :data:`core.budget.DEFAULT_MAX_BYTES`.
    fill : bool
        Treat the mesh as closed solids and make their inside scene too: a voxel whose centre
        is inside by the crossing parity of its rays along at least two of the three axes.
        Use it for meshes of closed objects (thick walls, pillars), not for a room made of
        single faces (its air would count as inside).

    Returns
    -------
    VoxelGrid

    Notes
    -----
    A voxel is scene iff one of the three axis-parallel rays through its centre hits a
    triangle within the voxel, i.e. the segment ``centre +- voxel_size / 2`` along x, y or z
    meets the mesh (a "naive" digital surface: about one voxel thick). Hits are exact in
    float64 and watertight across shared edges, so the result does not depend on the order
    of the triangles, and no engine other than NumPy is needed.

    Examples
    --------
    A single square wall at x = 0.5 in a unit box, 4 voxels per side:

    >>> import numpy as np
    >>> v = np.array([[0.5, 0, 0], [0.5, 1, 0], [0.5, 1, 1], [0.5, 0, 1]])
    >>> g = voxelize(v, [[0, 1, 2], [0, 2, 3]], voxel_size=0.25, bounds=[[0, 0, 0], [1, 1, 1]])
    >>> g.shape, g.solid.sum(axis=(1, 2)).tolist()
    ((4, 4, 4), [0, 0, 16, 0])
    >>> g.to_world([2, 0, 0]).tolist(), g.to_voxel([0.6, 0.1, 0.9]).tolist()
    ([0.625, 0.125, 0.125], [2, 0, 3])
    """
    resolution, voxel_size, padding, bounds = check_size(resolution, voxel_size, padding, bounds)
    mesh = clean_mesh(vertices, triangles)
    geometry = grid_geometry(mesh, resolution, voxel_size, bounds, padding)
    return voxelize_checked(mesh, geometry, max_bytes=max_bytes, fill=fill)


def voxelize_checked(mesh, geometry, *, max_bytes=None, fill=False) -> VoxelGrid:
    """:func:`voxelize` after its arguments are checked: ``mesh`` from :func:`clean_mesh`,
    ``geometry`` the grid's ``(origin, size, shape, asked, extent, padding)`` from
    :func:`grid_geometry`. The budget is checked here, before anything is allocated."""
    origin, size, shape, asked, extent, padding = geometry
    check_budget(shape, max_bytes, extent, padding, asked)
    corners = corner_columns(mesh.vertices, mesh.triangles)  # [coordinate, corner, triangle]
    lo = np.array([corners[c].min() for c in range(3)])
    hi = np.array([corners[c].max() for c in range(3)])
    # voxel units, voxel centres on the integer lattice; the same vertex gives the same bits
    # in every triangle that uses it
    if not np.isfinite((np.stack([lo, hi]) - origin) / size).all():  # the extremes bound the rest
        raise ValueError("the mesh coordinates overflow at this voxel size; use a larger voxel_size")
    corners -= origin[:, None, None]  # in place: the same operations, no new (3, 3, m) arrays
    corners /= size
    corners -= 0.5
    # each triangle's box on the lattice, per coordinate: first and last centre inside it,
    # and its extent in depth (shared by the three axes)
    low = np.minimum(corners[:, 0], corners[:, 1])
    np.minimum(low, corners[:, 2], out=low)
    high = np.maximum(corners[:, 0], corners[:, 1])
    np.maximum(high, corners[:, 2], out=high)
    box = (np.ceil(low).astype(np.int64), np.floor(high).astype(np.int64), low, high)
    solid = np.zeros(shape, dtype=bool)
    votes = np.zeros(shape, dtype=np.uint8) if fill else None
    for axis in range(3):
        _cast_axis(corners, box, axis, solid, votes)
    filled = 0
    if fill:
        inside = (votes >= 2) & ~solid
        filled = int(inside.sum())
        solid |= inside
    return VoxelGrid(solid=solid, origin=origin, voxel_size=float(size), skipped_triangles=mesh.skipped,
                     non_finite_triangles=mesh.non_finite, filled_voxels=filled)


#: Resolutions the analysis can take (its sweeps index an axis with 16-bit positions).
MAX_RESOLUTION = 32767


def check_size(resolution=None, voxel_size=None, padding=1, bounds=None):
    """Check how a grid is asked for, once, where it is asked; returns the normalised
    ``(resolution, voxel_size, padding, bounds)`` (bounds a (2, 3) float array or None)."""
    if (resolution is None) == (voxel_size is None):
        raise ValueError("give exactly one of resolution (voxels along the longest side) or voxel_size "
                         "(world units); core.suggest_resolution can choose a resolution")
    if isinstance(padding, bool) or not isinstance(padding, (int, np.integer)) or padding < 0:
        raise ValueError(f"padding must be a whole number of voxels >= 0; got {padding!r}")
    if voxel_size is None:
        if (isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer))
                or not 1 <= resolution <= MAX_RESOLUTION):
            raise ValueError(f"resolution must be a whole number of voxels from 1 to {MAX_RESOLUTION}; "
                             f"got {resolution!r}")
        resolution = int(resolution)
    else:
        try:
            voxel_size = float(voxel_size)
        except (TypeError, ValueError):
            voxel_size = math.nan
        if not (math.isfinite(voxel_size) and voxel_size > 0):
            raise ValueError(f"voxel_size must be a positive length (> 0); got {voxel_size!r}")
    if bounds is not None:
        try:
            b = np.asarray(bounds, dtype=np.float64)
        except (TypeError, ValueError):
            b = np.zeros(0)
        if b.shape != (2, 3) or not np.isfinite(b).all():
            raise ValueError(f"bounds must be finite [[xmin, ymin, zmin], [xmax, ymax, zmax]]; got {bounds!r}")
        flat = np.flatnonzero(b[1] <= b[0])
        if len(flat):
            raise ValueError(f"bounds are flat or inverted along {'xyz'[flat[0]]} "
                             f"(min {b[0, flat[0]]} >= max {b[1, flat[0]]}): a box to voxelize needs thickness")
        bounds = b
    return resolution, voxel_size, int(padding), bounds


def mesh_box(mesh):
    """World (lo, hi) corners of the box of the kept triangles."""
    used = np.zeros(len(mesh.vertices), bool)  # a mask, not np.unique: no sort of 3 m indices
    used[mesh.triangles.reshape(-1)] = True
    used = mesh.vertices[used]
    return used.min(axis=0), used.max(axis=0)


# World coordinates and voxel sizes beyond this (or voxels below its inverse) make areas and
# volumes overflow or underflow; Blender's own vertices stop at about 3.4e38 (32-bit floats).
WORLD_LIMIT = 1e30


def grid_geometry(mesh, resolution, voxel_size, bounds, padding):
    """Where the grid lies, from checked arguments (:func:`check_size`) and the mesh's box:
    ``(origin, voxel size, shape, asked, extent, padding)``, the last three for the budget's
    message. Explicit bounds take no padding."""
    lo, hi = mesh_box(mesh) if bounds is None else (bounds[0], bounds[1])
    if bounds is not None:
        padding = 0
    extent = hi - lo
    if extent.max() <= 0:
        raise ValueError("the mesh is a single point: its bounding box has no size to voxelize")
    size = float(extent.max()) / resolution if voxel_size is None else voxel_size
    scale = float(np.abs(np.concatenate([lo, hi])).max())
    if scale > WORLD_LIMIT or not WORLD_LIMIT ** -1 <= size <= WORLD_LIMIT:
        raise ValueError(f"the scene reaches {scale:g} units with voxels of {size:g}: outside what OpenPortals "
                         f"measures (coordinates up to {WORLD_LIMIT:g}, voxels of at least {WORLD_LIMIT ** -1:g} "
                         "units, where areas and volumes stay finite); scale the scene or apply its transforms")
    if size < scale * 1e-12:
        raise ValueError(f"voxel_size {size:g} is below the precision of coordinates as large as {scale:g}; "
                         "use a larger voxel_size or move the scene to the origin")
    shape = grid_shape(extent, size, padding)
    origin = np.asarray(lo, dtype=np.float64) - padding * size
    asked = f"resolution {resolution}" if voxel_size is None else f"voxel_size {voxel_size:g}"
    return origin, size, shape, asked, extent, padding


def _cast_axis(corners, box, axis, solid, votes):
    """Cast the rays along ``axis`` through every voxel centre; mark voxels holding a hit.

    ``corners`` (3 coordinates, 3 corners, m) are in voxel units with centres on the integer
    lattice; ``box`` holds, per coordinate and triangle, the first and last lattice value in
    the triangle's range and the range itself. With ``votes``, also add this axis's
    inside-parity (1 where an odd number of hits lies before the centre) for the solid fill.
    """
    u, w = (axis + 1) % 3, (axis + 2) % 3
    n_a, n_u, n_w = solid.shape[axis], solid.shape[u], solid.shape[w]
    pu, pw, pt = corners[u], corners[w], corners[axis]  # (3, m) each
    first, last, low, high = box

    # lattice points (rays) inside each projected triangle's box, clipped to the grid
    j0, k0 = np.maximum(first[u], 0), np.maximum(first[w], 0)
    nj = np.minimum(last[u], n_u - 1) - j0 + 1
    nk = np.minimum(last[w], n_w - 1) - k0 + 1
    live = (nj > 0) & (nk > 0) & (low[axis] <= n_a - 0.5)  # beyond the grid's far end: nothing
    if votes is None:
        live &= high[axis] >= -0.5  # ... nor, for the surface alone, before its near end
    live = np.flatnonzero(live)
    pu, pw, pt = pu[:, live], pw[:, live], pt[:, live]
    edges = _edge_functions(pu, pw)
    j0, k0, nk = j0[live], k0[live], nk[live]
    count = nj[live] * nk * edges.pop("proper")  # improper (edge-on) triangles: no candidates
    if not count.any():
        return
    tri_index = np.arange(len(live))
    strides = np.array(solid.strides) // solid.itemsize
    toggles = []
    # blocks of whole triangles, a new block every _CANDIDATES_PER_BLOCK candidates
    block = (np.cumsum(count) - count) // _CANDIDATES_PER_BLOCK
    cuts = np.concatenate([[0], np.flatnonzero(np.diff(block)) + 1, [len(live)]])
    for b0, b1 in zip(cuts[:-1], cuts[1:]):
        tri = tri_index[b0:b1]
        cnt = count[b0:b1]
        rep = np.repeat(np.arange(len(tri)), cnt)
        first = np.cumsum(cnt) - cnt
        off = np.arange(len(rep)) - first[rep]
        tr = tri[rep]
        j = j0[tr] + off // nk[tr]
        k = k0[tr] + off % nk[tr]
        ju, kw = j.astype(np.float64), k.astype(np.float64)
        inside = np.ones(len(rep), bool)
        weights = []
        for e in range(3):
            au, aw, du, dw, sign = (edges[key][e, tr] for key in ("au", "aw", "du", "dw", "sign"))
            val = du * (kw - aw) - dw * (ju - au)  # bit-identical for both triangles of an edge
            val *= sign  # > 0 inside; 0 on the edge: claimed by the triangle with sign +1 only
            inside &= (val > 0) | ((val == 0) & (sign > 0))
            weights.append(val)
        if not inside.any():
            continue
        keep = np.flatnonzero(inside)
        tr, j, k = tr[keep], j[keep], k[keep]
        w0, w1, w2 = (wt[keep] for wt in weights)  # weight of the vertex opposite each edge
        # edge e runs from vertex e to e+1, so its weight belongs to vertex e+2
        depth = (w0 * pt[2, tr] + w1 * pt[0, tr] + w2 * pt[1, tr]) / (w0 + w1 + w2)
        row = j * strides[u] + k * strides[w]
        cell = np.floor(depth + 0.5)
        on = (cell >= 0) & (cell < n_a)
        solid.ravel()[row[on] + cell[on].astype(np.int64) * strides[axis]] = True
        if votes is not None:
            # the hit flips inside/outside for every centre beyond it
            first_after = np.clip(np.floor(depth).astype(np.int64) + 1, 0, n_a)
            keep = first_after < n_a
            toggles.append(row[keep] + first_after[keep] * strides[axis])
    if votes is not None and toggles:
        flips, times = np.unique(np.concatenate(toggles), return_counts=True)
        parity = np.zeros(solid.shape, np.uint8)
        parity.ravel()[flips[times % 2 == 1]] = 1
        np.bitwise_xor.accumulate(parity, axis=axis, out=parity)
        votes += parity


def _edge_functions(pu, pw):
    """Per edge and triangle (arrays (3, m)), the canonical edge (start point, direction) and
    the side of the opposite corner, for the watertight point-in-triangle test. Edge e runs
    from corner e to corner e + 1."""
    nxt, opp = [1, 2, 0], [2, 0, 1]
    au, aw, bu, bw = pu, pw, pu[nxt], pw[nxt]
    swap = (bu < au) | ((bu == au) & (bw < aw))  # canonical order: lexicographic (u, w)
    au, bu = np.where(swap, bu, au), np.where(swap, au, bu)
    aw, bw = np.where(swap, bw, aw), np.where(swap, aw, bw)
    du, dw = bu - au, bw - aw
    side = du * (pw[opp] - aw) - dw * (pu[opp] - au)
    sign = np.sign(side)
    # proper in this projection: no corner on the line of the opposite edge, and the three
    # edges agree on the orientation (they do for any triangle of non-zero projected area)
    orient = np.where(swap, -sign, sign)
    proper = (sign != 0).all(0) & (orient == orient[0]).all(0)
    return {"au": au, "aw": aw, "du": du, "dw": dw, "sign": sign, "proper": proper}
