"""Ray sampling from a point of empty space: locally, or through opening portals (Section 4).

Two functions, each returning rays with their solid-angle pdf so a renderer could use them:

- :func:`sample_local_rays`: uniform directions on the sphere (a point in empty space), or
  cosine-weighted / uniform on the hemisphere of a surface point when ``normal`` is given.
- :func:`sample_portal_rays`: pick a portal of the origin's region with probability
  proportional to its area (or to its approximate solid angle seen from the origin), a uniform
  point on it, and the ray from the origin through that point (the paper's Figs. 6-9). By
  default only the parts of the portal faces that the origin sees through are sampled (the
  paper's concave-region limitation, :class:`Through`).

Everything is in world units, in the frame of the analysed grid (``result.grid``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .outcomes import voxel_visible
from .pdf import square_pdf
from .routes import geometric_route_portals, portal_faces_world, portals_of, route_portals
from .visibility import through_squares, visible_faces

STRATEGIES = ("local", "portal")
WEIGHTS = ("area", "solid_angle")
HEMISPHERES = ("cosine", "uniform")
ROUTES = ("length", "portals")

class ShadowWarning(UserWarning):
    """No sampled portal point is visible from the origin: every ray would hit geometry."""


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
    visible : (n,) bool, portal rays: the sampled point is visible from the origin through
        empty voxels (a conservative test); True for local rays.
    """

    origins: np.ndarray = field(repr=False)
    directions: np.ndarray = field(repr=False)
    pdf: np.ndarray = field(repr=False)
    portal: np.ndarray = field(repr=False)
    points: np.ndarray = field(repr=False)
    region: int
    strategy: str
    visible: np.ndarray = field(default=None, repr=False)

    def __len__(self) -> int:
        return int(self.origins.shape[0])


@dataclass(frozen=True)
class Route:
    """Aim portal rays along the region graph's shortest routes to a world point.

    Attributes
    ----------
    target : (3,) world point in another region than the origin's.
    hop : int, aim at the portals of the ``hop``-th step of the shortest routes (1 = the origin
        region's own portals; 2 = the far side of the first region on the way, which for a
        narrow passage region is the passage's exit).
    by : {"length", "portals"}, shortest by world length (origin -> portal centroids -> target;
        every first portal within 15% of the shortest is kept), or by the number of portals
        crossed (every first hop of a fewest-portals route).
    """

    target: np.ndarray = field(repr=False)
    hop: int = 1
    by: str = "length"

    def __post_init__(self):
        if self.by not in ROUTES:
            raise ValueError(f"Route.by must be one of {ROUTES}; got {self.by!r}")


@dataclass(frozen=True)
class Through:
    """Options of ``visibility="through"``: sample the parts of the portal faces whose centre ray
    from the origin stays clear ``beyond`` passage diameters past them (else a half, a quarter
    of that), split into ``subdivide``-squared squares on the edge of what is kept
    (:func:`core.rays.visibility.through_squares`).

    Attributes
    ----------
    subdivide : int >= 1, squares per face side.
    beyond : float >= 0, the clearance past a face in diameters of its portal's passage.
    """

    subdivide: int = 4
    beyond: float = 2.0

    def __post_init__(self):
        k = self.subdivide
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
            raise ValueError(f"subdivide must be a whole number of squares per face side, 1 or more; got {k!r}")
        if not np.isfinite(self.beyond) or self.beyond < 0:
            raise ValueError(f"beyond must be a length of 0 or more passage diameters; got {self.beyond!r}")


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


def sample_local_rays(result, origin, n, *, normal=None, hemisphere="cosine", seed=None) -> Rays:
    """Sample ``n`` rays from a world point in directions that ignore the portals.

    Parameters
    ----------
    result : :class:`core.AnalysisResult` (it knows its grid and the grid's frame in the world).
    origin : (3,) world point in empty space, or on a surface when ``normal`` is given.
    n : int, number of rays.
    normal : (3,) or None
        None: uniform directions on the sphere. Else the hemisphere around ``normal`` (a surface
        point: its region is found just off the surface).
    hemisphere : {"cosine", "uniform"}, with ``normal``.
    seed : int, numpy Generator or None.

    Returns
    -------
    Rays
        ``strategy="local"``, ``portal`` -1, ``points`` NaN, ``visible`` True.

    Examples
    --------
    >>> import core
    >>> solid = np.ones((5, 5, 5), bool); solid[1:4, 1:4, 1:4] = False
    >>> rays = sample_local_rays(core.analyze(solid), [2.5, 2.5, 2.5], 3, seed=0)
    >>> rays.directions.shape, bool(np.allclose(rays.pdf, 1 / (4 * np.pi)))
    ((3, 3), True)
    """
    n = _check_count(n)
    if hemisphere not in HEMISPHERES:
        raise ValueError(f"hemisphere must be one of {HEMISPHERES}; got {hemisphere!r}")
    rng = np.random.default_rng(seed)
    o = np.asarray(origin, np.float64).reshape(-1)
    region = _origin_region(result, o, normal)
    d, pdf = _local(rng, n, normal, hemisphere)
    return Rays(np.broadcast_to(o, (n, 3)).copy(), d, pdf, np.full(n, -1, np.int64),
                np.full((n, 3), np.nan), region, "local", np.ones(n, bool))


def sample_portal_rays(result, origin, n, *, aim=None, visibility="through", scene=None, weight="area",
                       seed=None) -> Rays:
    """Sample ``n`` rays from a world point through the opening portals of its region.

    Parameters
    ----------
    result : :class:`core.AnalysisResult`.
    origin : (3,) world point in empty space.
    n : int, number of rays.
    aim : None, int, (3,) world point or :class:`Route`
        None: all the origin region's portals (the paper's Fig. 7). An int: every ray through
        ``result.portals[aim]`` (Fig. 8). A world point, or a :class:`Route` to one: the origin
        region's portals that begin a shortest route to the point's region in the region graph.
    visibility : "through" (the default), :class:`Through`, "auto", True or False
        Which parts of the chosen portal faces are sampled. ``"through"`` (``Through()``): the
        parts whose centre ray stays clear some way past the face (:class:`Through`); where no
        part does, as ``"auto"``. ``"auto"``: the faces whose centre is visible from the origin,
        else all. ``True``: those faces, and a ValueError where none is. ``False``: all faces.
    scene : :class:`core.RayScene` or None
        Exact visibility tests against the triangles; None walks the empty voxels (conservative).
    weight : {"area", "solid_angle"}
        How a portal is chosen: by area, or by its approximate solid angle from the origin
        (sum over faces of area * |cos| / r^2). The point on it is always uniform by area.
    seed : int, numpy Generator or None.

    Returns
    -------
    Rays

    Notes
    -----
    When no sampled point on the chosen portals is visible from the origin through empty voxels
    (the origin lies in a shadow of its own region, the paper's concave-region limitation), a
    :class:`ShadowWarning` says so: every ray would hit a wall. ``Rays.visible`` records, per
    ray, whether its point is visible that way.

    Portal pdf: a face f of the chosen portals has probability P(portal) / faces(portal); a
    uniform point y on it has area density P / A(portal), and a direction's solid-angle density
    is the sum, over every sampled face the ray crosses, of P / A * r^2 / |cos theta|. With
    ``"through"`` the same holds with the kept squares for faces.
    """
    n = _check_count(n)
    portal, route = _aim(aim)
    through = _check_visibility(visibility, weight)
    rng = np.random.default_rng(seed)
    o = np.asarray(origin, np.float64).reshape(-1)
    region = result.region_at(o)
    target, hop, by = (None, 1, "length") if route is None else (route.target, route.hop, route.by)
    faces = _portal_faces(result, choose_portals(result, o, region, portal, target, hop, by))
    if through is not None:
        for b in (through.beyond, through.beyond / 2, through.beyond / 4):  # a short room beyond: ask less
            squares = through_squares(result, o, faces, scene, int(through.subdivide), float(b))
            if len(squares[0]):
                faces, visibility = squares, False  # every kept square is sampled
                break
    keep = (_visible_faces(result, o, faces, scene, required=visibility is True) if visibility
            else np.ones(len(faces[0]), bool))
    return _portal_rays(result, o, region, faces, keep, n, rng, weight)


def _origin_region(result, o, normal):
    """The region of the origin; a surface point (with ``normal``) is probed just off the surface."""
    if normal is not None and result.labels[result.grid.voxel_of(o)] == 0:
        return result.region_at(o + _frame(normal)[2] * 0.5 * result.voxel_size)
    return result.region_at(o)


def _check_count(n):
    """The number of rays as an int, or a clear ValueError."""
    if int(n) < 0:
        raise ValueError(f"n must be a non-negative number of rays; got {n}")
    return int(n)


def _aim(aim):
    """(portal index or None, :class:`Route` or None) from ``aim``."""
    if aim is None or isinstance(aim, Route):
        return None, aim
    if isinstance(aim, (int, np.integer)) and not isinstance(aim, (bool, np.bool_)):
        return int(aim), None
    try:
        point = np.asarray(aim, np.float64)
    except (TypeError, ValueError):
        point = None
    if point is None or point.shape != (3,):
        raise ValueError(f"aim must be None, a portal index, a world point (x, y, z) or a core.Route; got {aim!r}")
    return None, Route(point)


def _check_visibility(visibility, weight):
    """The :class:`Through` options of ``visibility`` (None for the other modes), or a ValueError."""
    if weight not in WEIGHTS:
        raise ValueError(f"weight must be one of {WEIGHTS}; got {weight!r}")
    if isinstance(visibility, Through):
        return visibility
    if isinstance(visibility, str) and visibility == "through":
        return Through()
    if visibility not in (False, True, "auto"):
        raise ValueError(f"visibility must be False, True, 'auto', 'through' or a core.Through; got {visibility!r}")
    return None


def choose_portals(result, origin, region, portal=None, target=None, hop=1, route_by="length") -> np.ndarray:
    """Indices in ``result.portals`` to aim through: ``portal``; the first portals of the
    shortest routes to the region of world point ``target``; or all portals of ``region``."""
    if portal is not None and target is not None:
        raise ValueError("give portal= or target=, not both")
    if portal is not None:
        if not 0 <= int(portal) < len(result.portals):
            raise ValueError(f"portal must be an index in 0..{len(result.portals) - 1}; got {portal}")
        return np.array([int(portal)])
    chosen = portals_of(result, region)
    if not len(chosen):
        raise ValueError(f"the origin's region {region} has no portal: no neighbour region to aim at "
                         "(it is closed, or the scene is a single region at this resolution)")
    if target is None:
        return chosen
    goal = result.region_at(target)
    if goal == region:
        raise ValueError(f"the target lies in the origin's region {region}; nothing to pass through")
    if route_by == "portals":
        return route_portals(result, region, goal, int(hop))
    return geometric_route_portals(result, origin, target, region, goal, int(hop))


def _portal_faces(result, chosen):
    """World centres, axes, areas of the faces of the chosen portals, and which portal owns each."""
    parts = [portal_faces_world(result.portals[i], result.grid) + (np.full(result.portals[i].face_count, i),)
             for i in chosen]
    return tuple(np.concatenate(col) for col in zip(*parts))


def _visible_faces(result, o, faces, scene, required=True):
    """Bool per face: its centre is visible from ``o`` (against ``scene`` triangles, or through
    empty voxels). Where none is: an error if ``required``, else every face."""
    centres = faces[0]
    keep = visible_faces(result, o, centres, scene)
    if not keep.any():
        if required:
            raise ValueError("no face of the chosen portal(s) is visible from the origin")
        return np.ones(len(centres), bool)
    return keep


def _face_probabilities(o, faces, keep, weight):
    """Probability of each face: its portal's weight (area or approximate solid angle), shared
    among the portal's kept faces by area."""
    centres, axis, area, owner = faces
    face_prob = np.zeros(len(centres))
    weights = {}
    for i in np.unique(owner):
        m = (owner == i) & keep
        if not m.any():
            continue
        if weight == "area":
            weights[i] = area[m].sum()
        else:
            v = centres[m] - o
            r2 = (v * v).sum(1)
            cos = np.abs(v[np.arange(len(v)), axis[m]]) / np.sqrt(r2)
            weights[i] = float((area[m] * cos / r2).sum())
    total = sum(weights.values())
    for i, w in weights.items():
        m = (owner == i) & keep
        face_prob[m] = (w / total) * area[m] / area[m].sum()
    return face_prob


def _portal_rays(result, o, region, faces, keep, n, rng, weight):
    centres, axis, area, owner = faces
    face_prob = _face_probabilities(o, faces, keep, weight)
    f = rng.choice(len(centres), size=n, p=face_prob / face_prob.sum())
    uv = rng.random((n, 2)) - 0.5
    pts = centres[f].copy()
    others = np.array([[1, 2], [0, 2], [0, 1]])[axis[f]]
    side = np.sqrt(area[f])  # a voxel face, or a square of one
    for c in range(2):
        pts[np.arange(n), others[:, c]] += uv[:, c] * side
    v = pts - o
    d = v / np.linalg.norm(v, axis=1)[:, None]
    sel = face_prob > 0
    pdf = square_pdf(o, d, result.grid.origin, centres[sel], axis[sel], np.sqrt(area[sel]), face_prob[sel])
    visible = voxel_visible(result.grid, o, pts) if n else np.zeros(0, bool)
    if n and not visible.any():
        warnings.warn(f"no ray from {np.round(o, 3).tolist()} can pass the portal(s) it is aimed at: the "
                      f"origin lies in a shadow of its region {region} (a concave region); every ray would "
                      "hit geometry. Move the origin, or aim at a visible intermediate point "
                      "(visibility=True refuses instead)", ShadowWarning, stacklevel=3)
    origins = np.broadcast_to(o, (n, 3)).copy()
    return Rays(origins, d, pdf, owner[f].astype(np.int64), pts, region, "portal", visible)
