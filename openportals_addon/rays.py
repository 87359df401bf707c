"""Ray bundles for the diagnostic panel (no bpy): sampling, tracing backends, outcomes.

Strategies (paper, Section 4): ``local`` samples directions uniformly on the sphere around the
origin; ``portal`` picks a portal of the origin's region with probability proportional to its
area, a uniform point on it, and aims at that point. When the core provides
``core.sample_rays`` (branch ``sampling``) it is used instead for the forest labeling; the
add-on's own sampling covers the opening labeling and older cores.
"""

from __future__ import annotations

import numpy as np

from ._core import core
from .run import OpenPortalsError

OUTCOMES = ("hit", "neighbour", "escaped")  # hit geometry first / entered a neighbour / left the grid
OUTCOME_COLORS = {"hit": (0.8, 0.08, 0.05, 1.0), "neighbour": (0.1, 0.75, 0.15, 1.0),
                  "escaped": (0.1, 0.35, 0.9, 1.0)}


def region_at(extraction, point):
    g = extraction.grid
    ijk = g.to_voxel(np.asarray(point, np.float64)[None])[0]
    if np.any(ijk < 0) or np.any(ijk >= np.array(g.shape)):
        return 0
    return int(extraction.labels[tuple(ijk)])


def sample_local(origin, n, rng):
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.repeat(np.asarray(origin, np.float64)[None], n, 0), d


def sample_portal(extraction, origin, n, rng):
    label = region_at(extraction, origin)
    if label == 0:
        raise OpenPortalsError("The ray origin is not in the empty space of the grid: move the 3D cursor "
                               "or the origin object into an empty region")
    mine = [p for p in extraction.portals if label in p.regions]
    if not mine:
        raise OpenPortalsError(f"Region {label} has no portal to sample")
    area = np.array([p.area for p in mine], np.float64)
    pick = rng.choice(len(mine), size=n, p=area / area.sum())
    g = extraction.grid
    pts = np.empty((n, 3))
    for i, p in enumerate(mine):
        sel = np.flatnonzero(pick == i)
        if not len(sel):
            continue
        f = p.faces[rng.integers(0, len(p.faces), len(sel))].astype(np.float64)
        ax = f[:, 3].astype(int)
        corner = f[:, :3].copy()
        corner[np.arange(len(sel)), ax] += 1.0  # the face lies on the far side of voxel (i, j, k)
        jitter = rng.random((len(sel), 3))
        jitter[np.arange(len(sel)), ax] = 0.0
        pts[sel] = g.origin + (corner + jitter) * g.voxel_size
    o = np.repeat(np.asarray(origin, np.float64)[None], n, 0)
    d = pts - o
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    return o, d


def sample(extraction, origin, n, strategy="local", seed=0, normal=None):
    """Origins and unit directions of ``n`` rays from ``origin`` (world).

    strategy : "local" (uniform sphere), "hemisphere" (uniform hemisphere around ``normal``),
    or "portal" (through the origin region's portals, area-weighted).
    """
    if strategy not in ("local", "hemisphere", "portal"):
        raise OpenPortalsError(f"Unknown strategy {strategy!r}")
    if strategy == "hemisphere":
        normal = np.asarray(normal if normal is not None else (0.0, 0.0, 1.0), np.float64)
        normal = normal / np.linalg.norm(normal)
    if hasattr(core, "sample_rays") and extraction.settings.labeling == "forest":
        if strategy == "portal" and region_at(extraction, origin) == 0:
            sample_portal(extraction, origin, 0, np.random.default_rng())  # raises the clear message
        kw = {"normal": normal, "hemisphere": "uniform"} if strategy == "hemisphere" else {}
        try:
            out = core.sample_rays(extraction.analysis, extraction.grid, np.asarray(origin, float), int(n),
                                   strategy="portal" if strategy == "portal" else "local", seed=seed, **kw)
        except ValueError as exc:
            raise OpenPortalsError(f"Cannot sample rays here: {exc}") from exc
        return np.asarray(out.origins, float).reshape(-1, 3), np.asarray(out.directions, float).reshape(-1, 3)
    rng = np.random.default_rng(seed)
    if strategy == "local":
        return sample_local(origin, n, rng)
    if strategy == "hemisphere":
        o, d = sample_local(origin, n, rng)
        return o, np.where((d @ normal)[:, None] < 0, -d, d)
    return sample_portal(extraction, origin, n, rng)


class _CoreTracer:
    def __init__(self, v, t, backend="auto"):
        self.scene = core.RayScene(v, t, backend=backend)
        self.name = "core " + self.scene.backend

    def first_hit(self, origins, directions):
        d = np.asarray(self.scene.first_hit(origins, directions).distance, np.float64)
        return np.where(np.isfinite(d) & (d >= 0), d, np.inf)


def embree_available():
    from ._core import core as c
    return bool(c.raytrace.embree_available())


def make_tracer(vertices, triangles, fallback=None):
    """The fastest first-hit tracer here: the core's RayScene on Embree; without embreex,
    ``fallback`` (the add-on passes Blender's BVHTree), else the core's NumPy engine."""
    v = np.asarray(vertices, np.float64)
    t = np.asarray(triangles, np.int64)
    if embree_available():
        return _CoreTracer(v, t, "embree")
    if fallback is not None:
        return fallback(v, t)
    return _CoreTracer(v, t, "numpy")


def classify(extraction, origins, directions, hit_distance):
    """Outcome of each ray: the first neighbour region entered before the first hit.

    Marches the labels at half-voxel steps up to the hit (or the grid exit). Returns
    ``(outcome, neighbour_label, end_distance)``: outcome indexes :data:`OUTCOMES`.
    """
    g = extraction.grid
    lab = extraction.labels
    shape = np.array(g.shape)
    lo, hi = g.origin, g.origin + shape * g.voxel_size
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(directions > 0, (hi - origins) / directions,
                      np.where(directions < 0, (lo - origins) / directions, np.inf)).min(1)
    t_exit = np.maximum(t1, 0.0)
    end = np.minimum(hit_distance, t_exit)
    L0 = np.array([region_at(extraction, o) for o in origins[:1]] * len(origins))
    step = 0.5 * g.voxel_size
    m = int(np.ceil(np.nanmax(end[np.isfinite(end)], initial=0.0) / step)) + 1
    outcome = np.where(np.isfinite(hit_distance) & (hit_distance <= t_exit), 0, 2)
    neigh = np.zeros(len(origins), np.int64)
    found = np.zeros(len(origins), bool)
    for s in range(0, m, 256):
        ts = (np.arange(s, min(m, s + 256)) * step)[None, :]
        p = origins[:, None] + directions[:, None] * ts[..., None]
        ijk = np.floor((p - g.origin) / g.voxel_size).astype(np.int64)
        inside = (ijk >= 0).all(-1) & (ijk < shape).all(-1) & (ts < end[:, None])
        ijk = np.clip(ijk, 0, shape - 1)
        L = np.where(inside, lab[ijk[..., 0], ijk[..., 1], ijk[..., 2]], 0)
        other = (L > 0) & (L != L0[:, None]) & ~found[:, None]
        first = other.argmax(1)
        hitnow = other.any(1)
        neigh[hitnow] = L[hitnow, first[hitnow]]
        end[hitnow] = ts[0, first[hitnow]]
        found |= hitnow
    outcome[found] = 1
    length = np.where(np.isfinite(hit_distance), np.minimum(hit_distance, t_exit), t_exit)
    return outcome, neigh, length


def bundle_stats(outcome, neighbour, origin_region, strategy, backend):
    n = int(len(outcome))
    nb = {}
    for lab in np.unique(neighbour[outcome == 1]):
        nb[str(int(lab))] = int((neighbour[outcome == 1] == lab).sum())
    left = int((outcome != 0).sum())
    return {"rays": n, "origin_region": int(origin_region), "strategy": strategy, "backend": backend,
            "left_region": left, "fraction_left": left / n if n else 0.0,
            "hit_first": int((outcome == 0).sum()), "fraction_hit_first": float((outcome == 0).mean()) if n else 0.0,
            "entered_neighbour": int((outcome == 1).sum()), "escaped_grid": int((outcome == 2).sum()),
            "neighbours": nb}
