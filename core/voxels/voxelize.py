"""Leak-free voxelization of a triangle mesh, and the reachable empty space (issue 3).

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
from dataclasses import dataclass, field

import cc3d
import numpy as np

from . import budget
from ._mesh import as_mesh, corner_columns, degenerate
from ._validate import as_solid

# Candidate (triangle, lattice point) pairs tested in one vectorized block: bounds the
# voxelizer's transient memory to about 100 bytes x this, whatever the mesh.
_CANDIDATES_PER_BLOCK = 1 << 20


@dataclass(frozen=True)
class VoxelGrid:
    """A voxelized scene.

    Attributes
    ----------
    solid : (nx, ny, nz) bool ndarray
        True = scene voxel (S), False = empty space (E). Indexed ``[x, y, z]`` like the world.
    origin : (3,) float64
        World position (metres, or the scene's units) of the *min corner* of voxel (0, 0, 0).
    voxel_size : float
        Edge length of the cubic voxels, world units.
    skipped_triangles : int
        Zero-area triangles that were left out (they cover nothing).
    filled_voxels : int
        Voxels made scene by the solid fill (0 unless ``fill=True``).

    Notes
    -----
    Voxel ``(i, j, k)`` is the half-open cube ``origin + voxel_size * ([i, i+1) x [j, j+1) x
    [k, k+1))``; its centre is ``origin + voxel_size * (ijk + 0.5)``.
    """

    solid: np.ndarray = field(repr=False)
    origin: np.ndarray
    voxel_size: float
    skipped_triangles: int = 0
    filled_voxels: int = 0

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(int(n) for n in self.solid.shape)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) world min and max corners of the whole grid."""
        return np.stack([self.origin, self.origin + self.voxel_size * np.asarray(self.shape)])

    def to_world(self, ijk) -> np.ndarray:
        """World position of voxel *centres*: ``origin + voxel_size * (ijk + 0.5)``.

        ``ijk`` may be fractional (continuous voxel coordinates); shape (..., 3).
        """
        return self.origin + self.voxel_size * (np.asarray(ijk, dtype=np.float64) + 0.5)

    def to_voxel(self, xyz) -> np.ndarray:
        """Index (int64, shape (..., 3)) of the voxel whose half-open cube holds each point:
        ``floor((xyz - origin) / voxel_size)``. Not clipped: points outside the grid give
        indices outside ``0..shape-1``. ``to_voxel(to_world(ijk)) == ijk`` for integer ``ijk``.
        """
        return np.floor((np.asarray(xyz, dtype=np.float64) - self.origin) / self.voxel_size).astype(np.int64)

    def contains(self, ijk) -> np.ndarray:
        """Bool (...,): which voxel indices lie inside the grid."""
        ijk = np.asarray(ijk)
        return ((ijk >= 0) & (ijk < np.asarray(self.shape))).all(axis=-1)


def voxelize(vertices, triangles, *, resolution=None, voxel_size=None, bounds=None, padding=1,
             max_voxels=None, fill=False) -> VoxelGrid:
    """Voxelize a triangle mesh so that no 6-connected path of empty voxels crosses a surface.

    Parameters
    ----------
    vertices : (n, 3) float array, world space.
    triangles : (m, 3) int array of vertex indices. Zero-area triangles are skipped and
        counted (``skipped_triangles``); open surfaces, one-triangle-thick walls, duplicate and
        non-manifold faces are all fine.
    resolution : int, optional
        Voxels along the longest side of the bounds (before padding). Give this or ``voxel_size``.
    voxel_size : float, optional
        Edge length of the cubic voxels, world units.
    bounds : (2, 3) floats, optional
        World min and max corners of the region to model (a room, say); triangles outside
        are ignored. Default: the triangles' bounding box plus ``padding`` voxels on each side.
    padding : int
        Empty voxels added around the default bounds (not around explicit ``bounds``).
    max_voxels : int, optional
        Refuse grids with more voxels than this. Default: what fits
        :data:`core.budget.DEFAULT_MAX_BYTES` for voxelizing and the core's analysis.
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
    v, t = as_mesh(vertices, triangles)
    corners = corner_columns(v, t)  # [coordinate, corner, triangle]
    bad = degenerate(v, t, corners)
    if bad.all():
        raise ValueError(
            f"all {len(t)} triangles of the mesh have zero area (their corners are on one line "
            "or one point): there is no surface to voxelize"
        )
    skipped = int(bad.sum())
    if skipped:
        corners = np.ascontiguousarray(corners[:, :, ~bad])
    lo = np.array([corners[c].min() for c in range(3)])
    hi = np.array([corners[c].max() for c in range(3)])
    origin, size, shape = _grid_geometry(lo, hi, resolution, voxel_size, bounds, padding)
    _check_budget(shape, max_voxels, lo, hi, resolution, voxel_size, bounds, padding)

    # voxel units, voxel centres on the integer lattice; the same vertex gives the same bits
    # in every triangle that uses it
    if not np.isfinite((np.stack([lo, hi]) - origin) / size).all():  # the extremes bound the rest
        raise ValueError("the mesh coordinates overflow at this voxel size; use a larger voxel_size")
    corners = (corners - origin[:, None, None]) / size - 0.5
    # each triangle's box on the lattice, per coordinate: first and last centre inside it,
    # and its extent in depth (shared by the three axes)
    low = np.minimum(np.minimum(corners[:, 0], corners[:, 1]), corners[:, 2])
    high = np.maximum(np.maximum(corners[:, 0], corners[:, 1]), corners[:, 2])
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
    return VoxelGrid(solid=solid, origin=origin, voxel_size=float(size), skipped_triangles=skipped,
                     filled_voxels=filled)


def keep_reachable(solid, seeds) -> np.ndarray:
    """Make scene every empty voxel not 6-connected to a seed voxel.

    Parameters
    ----------
    solid : (nx, ny, nz) bool array, True = scene.
    seeds : (k, 3) int voxel indices (camera, lights, 3D cursor: ``grid.to_voxel(xyz)``).

    Returns
    -------
    (nx, ny, nz) bool array, a new grid: ``solid`` plus all empty space no seed can reach
    through faces of empty voxels (the outside of a closed building, sealed cavities).

    Raises
    ------
    ValueError if a seed is outside the grid, or if every seed is inside the scene (no empty
    space would be left).

    Examples
    --------
    >>> import numpy as np
    >>> s = np.zeros((5, 1, 1), bool); s[2] = True
    >>> keep_reachable(s, [[0, 0, 0]])[:, 0, 0].tolist()
    [False, False, True, True, True]
    """
    solid = as_solid(solid)
    seeds = np.asarray(seeds)
    if seeds.ndim == 1:
        seeds = seeds[None]
    if seeds.ndim != 2 or seeds.shape[1] != 3 or seeds.shape[0] == 0 or seeds.dtype.kind not in "iu":
        raise ValueError(f"seeds must be a non-empty (k, 3) array of integer voxel indices; got {seeds.shape}, {seeds.dtype}")
    outside = ~((seeds >= 0) & (seeds < np.asarray(solid.shape))).all(axis=1)
    if outside.any():
        raise ValueError(
            f"{int(outside.sum())} seed(s) lie outside the {solid.shape} grid (first: {seeds[outside][0].tolist()}); "
            "the camera, lights or cursor must be inside the voxelized bounds"
        )
    free = seeds[~solid[tuple(seeds.T)]]
    if len(free) == 0:
        raise ValueError(
            f"all {len(seeds)} seed(s) fall on scene voxels (inside a wall or an object), so no "
            "empty space is reachable; move them into the open or use a finer resolution"
        )
    labels = cc3d.connected_components(~solid, connectivity=6)
    keep = np.unique(labels[tuple(free.T)])
    return ~np.isin(labels, keep)


def _grid_geometry(lo, hi, resolution, voxel_size, bounds, padding):
    """(origin (3,), voxel size, shape) from the mesh box or explicit bounds."""
    if (resolution is None) == (voxel_size is None):
        raise ValueError("give exactly one of resolution (voxels along the longest side) or voxel_size "
                         "(world units); core.budget.suggest_resolution can choose a resolution")
    if not isinstance(padding, (int, np.integer)) or padding < 0:
        raise ValueError(f"padding must be a whole number of voxels >= 0; got {padding!r}")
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
        lo, hi, padding = b[0], b[1], 0
    extent = hi - lo
    if extent.max() <= 0:
        raise ValueError("the mesh is a single point: its bounding box has no size to voxelize")
    if voxel_size is None:
        if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) or resolution < 1:
            raise ValueError(f"resolution must be a whole number of voxels >= 1; got {resolution!r}")
        size = float(extent.max()) / int(resolution)
    else:
        size = float(voxel_size)
        if not (math.isfinite(size) and size > 0):
            raise ValueError(f"voxel_size must be a positive length; got {voxel_size!r}")
    if size < float(np.abs(np.concatenate([lo, hi])).max()) * 1e-12:
        raise ValueError(f"voxel_size {size:g} is below the precision of coordinates as large as "
                         f"{np.abs(np.concatenate([lo, hi])).max():g}; use a larger voxel_size or move the scene to the origin")
    shape = budget.grid_shape(extent, size, padding)
    origin = np.asarray(lo, dtype=np.float64) - padding * size
    return origin, size, shape


def _check_budget(shape, max_voxels, lo, hi, resolution, voxel_size, bounds, padding):
    limit = budget.default_max_voxels() if max_voxels is None else int(max_voxels)
    voxels = math.prod(shape)
    if voxels <= limit:
        return
    extent = (np.asarray(bounds, float)[1] - np.asarray(bounds, float)[0]) if bounds is not None else hi - lo
    pad = 0 if bounds is not None else padding
    fits = budget.resolution_that_fits(extent, limit, pad)
    need = budget.estimate_bytes(shape)
    asked = f"resolution {resolution}" if resolution is not None else f"voxel_size {voxel_size:g}"
    advice = (f"resolution={fits} (voxel_size {float(extent.max()) / fits:.4g}) fits" if fits
              else "not even one voxel per side fits")
    raise ValueError(
        f"{asked} needs a {' x '.join(map(str, shape))} grid = {voxels / 1e6:.1f} M voxels, about "
        f"{budget.format_bytes(need)} to voxelize and analyse; the budget is {limit / 1e6:.1f} M voxels. "
        f"{advice}; or pass tighter bounds, or raise max_voxels"
    )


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
