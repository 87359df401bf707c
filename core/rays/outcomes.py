"""What rays do: walked through the voxel grid (3-D DDA) and cast against the real triangles.

:func:`trace_outcomes` says, for each ray, whether it leaves the origin's region before it hits
geometry, through which portal, which region it reaches first and which regions it crosses,
walking the grid voxel by voxel (Amanatides-Woo, vectorised over rays) up to the geometry hit.
:func:`voxel_visible` is the same walk as a visibility test against scene voxels.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: What a ray does first, in the order of :attr:`RayOutcomes.outcome`.
OUTCOMES = ("hit", "neighbour", "escaped")


@dataclass(frozen=True)
class RayOutcomes:
    """What each ray of :func:`trace_outcomes` did.

    Attributes
    ----------
    exited : (n,) bool, the ray left the origin's region before hitting geometry.
    exit_portal : (n,) int64, index in ``result.portals`` of the portal it left through; -1.
    first_region : (n,) int32, the first other region it entered (0 if none).
    hit_first : (n,) bool, it hit geometry before leaving the origin's region.
    distance : (n,) float64, world distance travelled: to the geometry hit, or to where it leaves
        the grid if it hits nothing.
    exit_distance : (n,) float64, world distance at which it left the region (inf if it did not).
    visited : (n, m + 1) bool, ``visited[r, label]``: ray r crossed region ``label`` (column 0 unused).
    region : int, the origin's region.
    """

    exited: np.ndarray = field(repr=False)
    exit_portal: np.ndarray = field(repr=False)
    first_region: np.ndarray = field(repr=False)
    hit_first: np.ndarray = field(repr=False)
    distance: np.ndarray = field(repr=False)
    exit_distance: np.ndarray = field(repr=False)
    visited: np.ndarray = field(repr=False)
    region: int

    @property
    def exit_rate(self) -> float:
        return float(self.exited.mean()) if len(self.exited) else 0.0

    def reach_rate(self, label: int) -> float:
        """Fraction of rays that cross region ``label`` before they hit geometry."""
        return float(self.visited[:, int(label)].mean()) if len(self.exited) else 0.0

    @property
    def outcome(self) -> np.ndarray:
        """(n,) int8 index in :data:`OUTCOMES` of what each ray did first: hit geometry, entered
        a neighbour region, or left the grid without either."""
        out = np.full(len(self.exited), 2, np.int8)
        out[self.exited] = 1
        out[self.hit_first] = 0
        return out

    def summary(self, strategy: str = "", backend: str = "") -> dict:
        """Counts for a panel, a report or JSON: rays, how many left the region (entered a
        neighbour or the open), hit geometry first, and how many entered each neighbour."""
        n = len(self.exited)
        oc = self.outcome
        first = self.first_region[self.exited]
        labs, counts = np.unique(first, return_counts=True)
        left = int((oc != 0).sum())
        return {"rays": n, "origin_region": int(self.region), "strategy": strategy, "backend": backend,
                "left_region": left, "fraction_left": left / n if n else 0.0,
                "hit_first": int((oc == 0).sum()), "fraction_hit_first": float((oc == 0).mean()) if n else 0.0,
                "entered_neighbour": int((oc == 1).sum()), "escaped_grid": int((oc == 2).sum()),
                "neighbours": {str(int(a)): int(c) for a, c in zip(labs, counts)}}


def _walk(shape, g0, vs, o, d, tend, visit):
    """Walk rays through the grid voxel by voxel (Amanatides-Woo), vectorised over rays.

    ``visit(idx, ijk, t_in)`` is called for the active rays ``idx`` with the voxel each is in and
    the distance at which it entered that voxel; it returns a bool mask of rays to stop.
    Rays start in the voxel holding their origin and stop at ``tend`` or when they leave the grid.
    """
    shape = np.asarray(shape)
    n = len(o)
    rel = (o - g0) / vs
    ijk = np.floor(rel).astype(np.int64)
    step = np.where(d > 0, 1, -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(d != 0, vs / np.abs(d), np.inf)
        nxt = np.where(d > 0, ijk + 1 - rel, rel - ijk) * inv
    nxt = np.where(d != 0, nxt, np.inf)
    t_in = np.zeros(n)
    idx = np.arange(n)
    inside = np.all((ijk >= 0) & (ijk < shape), axis=1)
    idx, ijk, nxt, t_in, step, inv = idx[inside], ijk[inside], nxt[inside], t_in[inside], step[inside], inv[inside]
    while len(idx):
        stop = visit(idx, ijk, t_in)
        a = np.argmin(nxt, axis=1)
        r = np.arange(len(idx))
        t_in = nxt[r, a]
        ijk[r, a] += step[r, a]
        nxt[r, a] += inv[r, a]
        keep = (~stop) & (t_in < tend[idx]) & np.all((ijk >= 0) & (ijk < shape), axis=1)
        idx, ijk, nxt, t_in, step, inv = idx[keep], ijk[keep], nxt[keep], t_in[keep], step[keep], inv[keep]


def voxel_visible(grid, origin, points) -> np.ndarray:
    """Bool (k,): the segment from ``origin`` to each point crosses no scene voxel of ``grid``
    (conservative)."""
    solid = grid.solid
    shape, g0, vs = grid.shape, grid.origin, np.full(3, grid.voxel_size)
    p = np.asarray(points, np.float64).reshape(-1, 3)
    o = np.broadcast_to(np.asarray(origin, np.float64), p.shape).copy()
    v = p - o
    length = np.linalg.norm(v, axis=1)
    d = v / np.maximum(length, 1e-300)[:, None]
    # stop just short of the target so the voxel beyond a face point is not tested
    tend = length - 1e-6 * vs.min()
    blocked = np.zeros(len(p), bool)

    def visit(idx, ijk, t_in):
        s = solid[ijk[:, 0], ijk[:, 1], ijk[:, 2]] & (t_in < tend[idx])
        blocked[idx[s]] = True
        return s

    _walk(shape, g0, vs, o, d, tend, visit)
    return ~blocked


def reaches_box(rays, outcomes, lo, hi) -> np.ndarray:
    """Bool (n,): the part of each ray before its geometry hit passes through the world box [lo, hi].

    A region-free measure of "reaching an area" (a room), which does not depend on how finely
    the labeling splits that room.
    """
    o = np.asarray(rays.origins, np.float64)
    d = np.asarray(rays.directions, np.float64)
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - o) / d, (hi - o) / d
    tn = np.where(np.isnan(t1), -np.inf, np.minimum(t1, t2))
    tf = np.where(np.isnan(t2), np.inf, np.maximum(t1, t2))
    # a zero direction component: inside the slab or never
    flat = d == 0
    inside = (o >= lo) & (o <= hi)
    tn = np.where(flat, np.where(inside, -np.inf, np.inf), tn)
    tf = np.where(flat, np.where(inside, np.inf, -np.inf), tf)
    t_in = np.maximum(tn.max(axis=1), 0.0)
    t_out = np.minimum(tf.min(axis=1), outcomes.distance)
    return t_in < t_out


def trace_outcomes(result, scene, rays, max_distance=None) -> RayOutcomes:
    """Trace ``rays`` against the triangles of ``scene`` and walk them through the labels.

    Parameters
    ----------
    result : :class:`core.AnalysisResult` (it knows its grid and frame).
    scene : :class:`core.RayScene` of the real triangles.
    rays : :class:`Rays` (or anything with ``origins`` and ``directions``), all from one region.
    max_distance : float or None, stop walking after this world distance.

    Returns
    -------
    RayOutcomes

    Notes
    -----
    Scene voxels (label 0) crossed before the real geometry hit are walked through: the
    voxelization is conservative, so a ray grazing a wall passes voxels marked solid before it
    meets a triangle. A ray that hits no triangle is walked until it leaves the grid.
    """
    grid = result.grid
    shape, g0, vs = grid.shape, grid.origin, np.full(3, grid.voxel_size)
    o = np.asarray(rays.origins, np.float64)
    d = np.asarray(rays.directions, np.float64)
    d = d / np.linalg.norm(d, axis=1)[:, None]
    n = len(o)
    hits = scene.first_hit(o, d)
    tend = hits.distance.copy()
    # rays that hit nothing: walk to the grid's far side
    far = float(np.linalg.norm(vs * np.asarray(shape))) + float(np.linalg.norm(o - g0, axis=1).max(initial=0))
    tend[~np.isfinite(tend)] = far
    if max_distance is not None:
        tend = np.minimum(tend, float(max_distance))
    labels = result.labels
    m = int(labels.max())
    region = int(getattr(rays, "region", 0)) or result.region_at(o[0])
    start = np.array([labels[tuple(i)] if np.all((i >= 0) & (i < shape)) else 0
                      for i in np.floor((o - g0) / vs).astype(np.int64)])
    if np.any(start != region):
        raise ValueError("all rays must start in the same region of empty space")
    exited = np.zeros(n, bool)
    first = np.zeros(n, np.int32)
    exit_t = np.full(n, np.inf)
    visited = np.zeros((n, m + 1), bool)

    def visit(idx, ijk, t_in):
        lab = labels[ijk[:, 0], ijk[:, 1], ijk[:, 2]]
        live = t_in < tend[idx]
        visited[idx[live], lab[live]] = True
        new = live & (lab > 0) & (lab != region) & ~exited[idx]
        exited[idx[new]] = True
        first[idx[new]] = lab[new]
        exit_t[idx[new]] = t_in[new]
        return np.zeros(len(idx), bool)

    _walk(shape, g0, vs, o, d, tend, visit)
    visited[:, 0] = False
    pair = {p.regions: i for i, p in enumerate(result.portals)}
    exit_portal = np.array([pair.get((min(region, f), max(region, f)), -1) if f else -1 for f in first],
                           np.int64)
    dist = np.where(np.isfinite(hits.distance), hits.distance, np.minimum(tend, far))
    return RayOutcomes(exited=exited, exit_portal=exit_portal, first_region=first,
                       hit_first=hits.hit & ~exited, distance=dist, exit_distance=exit_t,
                       visited=visited, region=region)
