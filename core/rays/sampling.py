"""Ray sampling from a point of empty space: locally, or through opening portals (Section 4).

Two strategies, each returning rays with their solid-angle pdf so a renderer could use them:

- ``"local"``: uniform directions on the sphere (a point in empty space), or cosine-weighted /
  uniform on the hemisphere of a surface point when ``normal`` is given.
- ``"portal"``: pick a portal of the origin's region with probability proportional to its area
  (or to its approximate solid angle seen from the origin), a uniform point on it, and the ray
  from the origin through that point (the paper's Figs. 6-9). ``visibility=True`` keeps only
  portal faces whose centre is visible from the origin (the paper's concave-region limitation).

:func:`trace_outcomes` says what each ray does, against the real triangles: whether it leaves
the origin's region before it hits geometry, through which portal, which region it reaches
first and which regions it crosses, walking the voxel grid (3-D DDA, vectorised over rays) up
to the geometry hit.

Everything is in world units: the grid's ``origin`` is the world position of the min corner of
voxel (0, 0, 0) and ``voxel_size`` its edge length, as in :func:`core.voxelize`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

STRATEGIES = ("local", "portal")
WEIGHTS = ("area", "solid_angle")
HEMISPHERES = ("cosine", "uniform")

# Ray-face pairs tested at once when summing the pdf over every face a ray crosses.
_PAIRS_PER_BLOCK = 1 << 21


@dataclass(frozen=True)
class Rays:
    """Sampled rays, world units.

    Attributes
    ----------
    origins : (n, 3) float64, world.
    directions : (n, 3) float64, unit length.
    pdf : (n,) float64, density of each direction with respect to solid angle (per steradian).
    portal : (n,) int64, index in ``result.portals`` of the portal each ray was aimed through;
        -1 for local rays.
    points : (n, 3) float64, the sampled portal point (world); NaN for local rays.
    region : int, label of the origin's region.
    strategy : str.
    """

    origins: np.ndarray = field(repr=False)
    directions: np.ndarray = field(repr=False)
    pdf: np.ndarray = field(repr=False)
    portal: np.ndarray = field(repr=False)
    points: np.ndarray = field(repr=False)
    region: int
    strategy: str

    def __len__(self) -> int:
        return int(self.origins.shape[0])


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


# ----------------------------------------------------------------------------- grid helpers

def _grid_frame(grid):
    solid = np.asarray(grid.solid)
    g0 = np.asarray(grid.origin, np.float64).reshape(3)
    vs = np.broadcast_to(np.asarray(grid.voxel_size, np.float64), (3,)).copy()
    return solid.shape, g0, vs


def _check_result(result, grid):
    shape, _, _ = _grid_frame(grid)
    if tuple(result.labels.shape) != tuple(shape):
        raise ValueError(f"the analysis result has shape {tuple(result.labels.shape)} but the grid "
                         f"has shape {tuple(shape)}: pass the result of core.analyze(grid.solid)")


def region_of(result, grid, point) -> int:
    """Label of the region holding world ``point``, or a clear error if it is not in empty space."""
    shape, g0, vs = _grid_frame(grid)
    p = np.asarray(point, np.float64).reshape(-1)
    if p.shape != (3,) or not np.isfinite(p).all():
        raise ValueError(f"a point must be three finite world coordinates; got {point!r}")
    ijk = np.floor((p - g0) / vs).astype(np.int64)
    if np.any(ijk < 0) or np.any(ijk >= shape):
        hi = g0 + vs * np.asarray(shape)
        raise ValueError(f"point {p.tolist()} is outside the voxel grid (world box {g0.tolist()} - "
                         f"{hi.tolist()})")
    lab = int(result.labels[tuple(ijk)])
    if lab == 0:
        raise ValueError(f"point {p.tolist()} is inside geometry (voxel {ijk.tolist()} is a scene "
                         "voxel); move it into empty space")
    return lab


def portal_faces_world(portal, grid):
    """World geometry of a portal's faces: centres (k, 3), axis (k,) and one face's area (float)."""
    _, g0, vs = _grid_frame(grid)
    f = np.asarray(portal.faces, np.int64)
    axis = f[:, 3]
    centres = g0 + (f[:, :3] + 0.5) * vs
    centres[np.arange(len(f)), axis] += 0.5 * vs[axis]
    area = np.prod(vs) / vs[axis]
    return centres, axis, area


def portal_centroid(portal, grid) -> np.ndarray:
    """Area-weighted world centroid of a portal."""
    c, _, a = portal_faces_world(portal, grid)
    return (c * a[:, None]).sum(0) / a.sum()


def portals_of(result, label: int) -> np.ndarray:
    """Indices in ``result.portals`` of the portals bounding region ``label``."""
    return np.array([i for i, p in enumerate(result.portals) if label in p.regions], np.int64)


def route(result, start: int, goal: int) -> list:
    """Shortest route (fewest portals) from region ``start`` to ``goal`` in the region graph."""
    prev = {start: None}
    q = deque([start])
    while q:
        r = q.popleft()
        if r == goal:
            break
        for nb in result.regions[r - 1].neighbours:
            if nb not in prev:
                prev[nb] = r
                q.append(nb)
    if goal not in prev:
        raise ValueError(f"region {goal} cannot be reached from region {start} through portals")
    out, r = [], goal
    while r is not None:
        out.append(r)
        r = prev[r]
    return out[::-1]


def _first_hops(result, start: int, goal: int) -> list:
    """All neighbours of ``start`` that begin a shortest route to ``goal``."""
    dist = {goal: 0}
    q = deque([goal])
    while q:
        r = q.popleft()
        for nb in result.regions[r - 1].neighbours:
            if nb not in dist:
                dist[nb] = dist[r] + 1
                q.append(nb)
    if start not in dist:
        raise ValueError(f"the target's region {goal} cannot be reached from the origin's region "
                         f"{start} through portals: the passage between them may have closed at this "
                         "voxel size (a gap needs at least 2 voxels); try a finer grid "
                         "(core.diagnostics.check_passage suggests a resolution)")
    return [nb for nb in result.regions[start - 1].neighbours if dist.get(nb) == dist[start] - 1]


def _route_portals(result, start, goal, hop):
    """Portals of the ``hop``-th step of every shortest route from ``start`` to ``goal``."""
    if hop < 1:
        raise ValueError(f"hop must be 1 or more; got {hop}")
    frontier = {start}
    for _ in range(hop):
        nxt = {}
        for r in frontier:
            if r == goal:
                continue
            for h in _first_hops(result, r, goal):
                nxt.setdefault(r, set()).add(h)
        if not nxt:
            break
        pairs = {(min(a, b), max(a, b)) for a, hs in nxt.items() for b in hs}
        frontier = {b for hs in nxt.values() for b in hs}
    index = {p.regions: i for i, p in enumerate(result.portals)}
    return np.array(sorted(index[p] for p in pairs), np.int64)


def _geometric_route_portals(result, grid, origin, target, start, goal, hop, slack):
    """Portals of the ``hop``-th step of the geometrically shortest routes origin -> target.

    A route is a chain of portals, each entered from the region the previous one led into; its
    length is origin -> first portal centroid -> ... -> last portal centroid -> target, in world
    units. Every first portal whose best route is within ``(1 + slack)`` of the shortest is kept
    (so two column gaps of the same length both count), and the ``hop``-th portal of each.
    """
    import heapq

    cent = np.array([portal_centroid(p, grid) for p in result.portals])
    by_region = {}
    for i, p in enumerate(result.portals):
        for r in p.regions:
            by_region.setdefault(r, []).append(i)
    o, t = np.asarray(origin, float), np.asarray(target, float)
    heap = []
    for i in by_region.get(start, []):
        nxt = result.portals[i].regions[0] + result.portals[i].regions[1] - start
        heapq.heappush(heap, (float(np.linalg.norm(cent[i] - o)), (i,), nxt))
    best_state, best_first = {}, {}
    while heap:
        d, path, region = heapq.heappop(heap)
        key = (path[-1], region)
        if key in best_state:
            continue
        best_state[key] = d
        if region == goal:
            total = d + float(np.linalg.norm(cent[path[-1]] - t))
            if path[0] not in best_first or total < best_first[path[0]][0]:
                best_first[path[0]] = (total, path)
            continue
        for j in by_region.get(region, []):
            if j == path[-1]:
                continue
            nr = result.portals[j].regions[0] + result.portals[j].regions[1] - region
            if (j, nr) not in best_state:
                heapq.heappush(heap, (d + float(np.linalg.norm(cent[j] - cent[path[-1]])), path + (j,), nr))
    if not best_first:
        raise ValueError(f"the target's region {goal} cannot be reached from the origin's region "
                         f"{start} through portals: the passage between them may have closed at this "
                         "voxel size (a gap needs at least 2 voxels); try a finer grid "
                         "(core.diagnostics.check_passage suggests a resolution)")
    shortest = min(v[0] for v in best_first.values())
    paths = [v[1] for v in best_first.values() if v[0] <= (1 + slack) * shortest]
    return np.array(sorted({p[min(hop, len(p)) - 1] for p in paths}), np.int64)


# ----------------------------------------------------------------------------- 3-D DDA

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


def voxel_visible(solid, grid, origin, points) -> np.ndarray:
    """Bool (k,): the segment from ``origin`` to each point crosses no scene voxel (conservative)."""
    shape, g0, vs = _grid_frame(grid)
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


# ----------------------------------------------------------------------------- sampling

def _sphere(rng, n):
    z = rng.uniform(-1.0, 1.0, n)
    phi = rng.uniform(0.0, 2 * np.pi, n)
    s = np.sqrt(np.maximum(0.0, 1 - z * z))
    return np.column_stack([s * np.cos(phi), s * np.sin(phi), z])


def _frame(normal):
    nrm = np.asarray(normal, np.float64).reshape(3)
    length = np.linalg.norm(nrm)
    if not np.isfinite(length) or length == 0:
        raise ValueError(f"normal must be a non-zero finite vector; got {normal!r}")
    nrm = nrm / length
    helper = np.array([1.0, 0, 0]) if abs(nrm[0]) < 0.9 else np.array([0, 1.0, 0])
    t = np.cross(nrm, helper)
    t /= np.linalg.norm(t)
    return t, np.cross(nrm, t), nrm


def _local(rng, n, normal, hemisphere):
    if normal is None:
        return _sphere(rng, n), np.full(n, 1 / (4 * np.pi))
    t, b, nrm = _frame(normal)
    u1, u2 = rng.random(n), rng.random(n)
    phi = 2 * np.pi * u2
    if hemisphere == "cosine":
        r = np.sqrt(u1)
        z = np.sqrt(np.maximum(0.0, 1 - u1))
        pdf = z / np.pi
    else:
        z = u1
        r = np.sqrt(np.maximum(0.0, 1 - z * z))
        pdf = np.full(n, 1 / (2 * np.pi))
    local = np.column_stack([r * np.cos(phi), r * np.sin(phi), z])
    return local @ np.stack([t, b, nrm]), pdf


def _direction_pdf(o, d, centres, axis, area, face_prob):
    """Solid-angle pdf of directions ``d`` from ``o``: sum over every sampled face the ray crosses.

    A face f with probability ``face_prob[f]`` and a uniform point on it has area density
    face_prob / area; converted to solid angle by r^2 / |cos|. A ray may cross several faces of
    a folded portal, so the densities of all crossings add up.
    """
    n, k = len(d), len(centres)
    out = np.zeros(n)
    half = 0.5 * np.sqrt(area)  # faces are squares when voxels are cubes
    dens = face_prob / area
    block = max(1, _PAIRS_PER_BLOCK // max(k, 1))
    others = np.array([[1, 2], [0, 2], [0, 1]])[axis]  # (k, 2)
    for s in range(0, n, block):
        dd = d[s:s + block]
        da = dd[:, axis]  # (b, k)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (centres[np.arange(k), axis] - o[axis])[None, :] / da
        ok = np.isfinite(t) & (t > 0)
        hit = ok.copy()
        for c in range(2):
            oc = others[:, c]
            pc = o[oc][None, :] + t * dd[:, oc]
            hit &= np.abs(pc - centres[np.arange(k), oc][None, :]) <= half[None, :]
        cos = np.abs(da)
        with np.errstate(divide="ignore", invalid="ignore"):
            contrib = np.where(hit, dens[None, :] * t * t / cos, 0.0)
        out[s:s + block] = contrib.sum(axis=1)
    return out


def sample_rays(result, grid, origin, n, strategy="local", portal=None, target=None,
                visibility=False, seed=None, *, weight="area", normal=None, hemisphere="cosine",
                scene=None, hop=1, route_by="length") -> Rays:
    """Sample ``n`` rays from a world point, locally or through opening portals.

    Parameters
    ----------
    result : :class:`core.AnalysisResult` of ``core.analyze(grid.solid)``.
    grid : voxel grid (``.solid``, ``.origin``, ``.voxel_size``) from :func:`core.voxelize`.
    origin : (3,) world point in empty space.
    n : int, number of rays.
    strategy : {"local", "portal"}
    portal : int or None
        Portal strategy: aim every ray through ``result.portals[portal]`` (the paper's Fig. 8).
    target : (3,) world point or None
        Portal strategy: aim through the origin region's portals that begin a shortest route
        to the target's region in the region graph, area-weighted (see ``route_by``). With
        neither ``portal`` nor ``target``, all the origin region's portals are used,
        area-weighted (Fig. 7).
    visibility : bool
        Portal strategy: sample only portal faces whose centre is visible from the origin
        (through empty voxels, or against ``scene`` triangles when given).
    seed : int, numpy Generator or None.
    weight : {"area", "solid_angle"}
        How a portal is chosen: by area, or by its approximate solid angle from the origin
        (sum over faces of area * |cos| / r^2). The point on it is always uniform by area.
    normal : (3,) or None
        Local strategy from a surface point: sample the hemisphere around ``normal``.
    hemisphere : {"cosine", "uniform"}, with ``normal``.
    scene : :class:`core.RayScene` or None, exact visibility tests for ``visibility=True``.
    hop : int, with ``target``: aim at the portals of the ``hop``-th step of the shortest routes
        (1 = the origin region's own portals, the default; 2 = the far side of the first
        region on the way, which for a narrow passage region is the passage's exit).
    route_by : {"length", "portals"}, with ``target``: shortest by world length (origin ->
        portal centroids -> target; every first portal within 15% of the shortest is kept), or by
        the number of portals crossed (every first hop of a fewest-portals route).

    Returns
    -------
    Rays

    Notes
    -----
    Portal pdf: a face f of the chosen portals has probability P(portal) / faces(portal); a
    uniform point y on it has area density P / A(portal), and a direction's solid-angle density
    is the sum, over every sampled face the ray crosses, of P / A * r^2 / |cos theta|.
    """
    _check_result(result, grid)
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy must be one of {STRATEGIES}; got {strategy!r}")
    if weight not in WEIGHTS:
        raise ValueError(f"weight must be one of {WEIGHTS}; got {weight!r}")
    if route_by not in ("length", "portals"):
        raise ValueError(f"route_by must be 'length' or 'portals'; got {route_by!r}")
    if hemisphere not in HEMISPHERES:
        raise ValueError(f"hemisphere must be one of {HEMISPHERES}; got {hemisphere!r}")
    n = int(n)
    if n < 0:
        raise ValueError(f"n must be a non-negative number of rays; got {n}")
    rng = np.random.default_rng(seed)
    o = np.asarray(origin, np.float64).reshape(-1)
    probe = o
    if normal is not None:  # a surface point: find its region just off the surface
        _, _, vs = _grid_frame(grid)
        probe = o + _frame(normal)[2] * 0.5 * vs.min()
    region = region_of(result, grid, probe)
    origins = np.broadcast_to(o, (n, 3)).copy()

    if strategy == "local":
        if portal is not None or target is not None or visibility:
            raise ValueError("portal=, target= and visibility= apply to strategy='portal' only")
        d, pdf = _local(rng, n, normal, hemisphere)
        return Rays(origins, d, pdf, np.full(n, -1, np.int64), np.full((n, 3), np.nan), region, strategy)

    if portal is not None and target is not None:
        raise ValueError("give portal= or target=, not both")
    if portal is not None:
        if not 0 <= int(portal) < len(result.portals):
            raise ValueError(f"portal must be an index in 0..{len(result.portals) - 1}; got {portal}")
        chosen = np.array([int(portal)])
    else:
        chosen = portals_of(result, region)
        if not len(chosen):
            raise ValueError(f"the origin's region {region} has no portal: no neighbour region to aim at "
                             "(it is closed, or the scene is a single region at this resolution)")
        if target is not None:
            goal = region_of(result, grid, target)
            if goal == region:
                raise ValueError(f"the target lies in the origin's region {region}; nothing to pass through")
            if route_by == "portals":
                chosen = _route_portals(result, region, goal, int(hop))
            else:
                chosen = _geometric_route_portals(result, grid, o, target, region, goal, int(hop), 0.15)

    centres, axis, area, owner = [], [], [], []
    for i in chosen:
        c, a, ar = portal_faces_world(result.portals[i], grid)
        centres.append(c); axis.append(a); area.append(ar); owner.append(np.full(len(c), i))
    centres, axis, area, owner = map(np.concatenate, (centres, axis, area, owner))
    keep = np.ones(len(centres), bool)
    if visibility:
        if scene is not None:
            v = centres - o
            dist = np.linalg.norm(v, axis=1)
            keep = ~scene.occluded(np.broadcast_to(o, v.shape), v, tmax=dist * (1 - 1e-6))
        else:
            keep = voxel_visible(np.asarray(grid.solid), grid, o, centres)
        if not keep.any():
            raise ValueError("no face of the chosen portal(s) is visible from the origin")
    # probability of each portal, then uniform by area among its (kept) faces
    pw = {}
    for i in np.unique(owner):
        m = (owner == i) & keep
        a = area[m].sum()
        if a == 0:
            continue
        if weight == "area":
            pw[i] = a
        else:
            v = centres[m] - o
            r2 = (v * v).sum(1)
            cos = np.abs(v[np.arange(len(v)), axis[m]]) / np.sqrt(r2)
            pw[i] = float((area[m] * cos / r2).sum())
    total = sum(pw.values())
    face_prob = np.zeros(len(centres))
    for i, w in pw.items():
        m = (owner == i) & keep
        face_prob[m] = (w / total) * area[m] / area[m].sum()
    f = rng.choice(len(centres), size=n, p=face_prob / face_prob.sum())
    _, _, vs = _grid_frame(grid)
    uv = rng.random((n, 2)) - 0.5
    pts = centres[f].copy()
    others = np.array([[1, 2], [0, 2], [0, 1]])[axis[f]]
    for c in range(2):
        oc = others[:, c]
        pts[np.arange(n), oc] += uv[:, c] * vs[oc]
    v = pts - o
    d = v / np.linalg.norm(v, axis=1)[:, None]
    sel = face_prob > 0
    pdf = _direction_pdf(o, d, centres[sel], axis[sel], area[sel], face_prob[sel])
    return Rays(origins, d, pdf, owner[f].astype(np.int64), pts, region, strategy)


# ----------------------------------------------------------------------------- outcomes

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


def trace_outcomes(result, grid, scene, rays, max_distance=None) -> RayOutcomes:
    """Trace ``rays`` against the triangles of ``scene`` and walk them through the labels.

    Parameters
    ----------
    result : the analysis of ``grid.solid``.
    grid : the voxel grid.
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
    _check_result(result, grid)
    shape, g0, vs = _grid_frame(grid)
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
    region = int(getattr(rays, "region", 0)) or region_of(result, grid, o[0])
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
