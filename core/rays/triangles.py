"""Rays against a triangle mesh: one small interface, two engines (Embree via embreex, NumPy).

Like ``trimesh.ray``: the same call gives the same result on either engine, one is faster.
The Embree engine runs in float32 on a copy of the mesh moved to the origin and scaled to
unit size (so millimetre and kilometre scenes get the same relative precision); the NumPy
engine is an exact-as-float64 Möller-Trumbore test, chunked so memory stays bounded.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..voxels.mesh import clean_mesh

BACKENDS = ("auto", "embree", "numpy")

# NumPy engine: at most this many ray-triangle pairs are tested in one vectorized block
# (about 100 bytes each, so ~100 MB at the peak).
_PAIRS_PER_BLOCK = 1 << 20


def embree_available() -> bool:
    """True if embreex imports (the fast engine can be used)."""
    try:
        from embreex import rtcore_scene  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass(frozen=True)
class RayHits:
    """First hits of ``n`` rays, in world units.

    Attributes
    ----------
    distance : (n,) float64
        Distance from the ray origin to the hit along the ray, in world units (the length
        of the direction does not matter); ``inf`` where the ray hits nothing.
    triangle : (n,) int64
        Index of the hit triangle in the ``triangles`` given to :class:`RayScene`; -1 where none.
    point : (n, 3) float64
        World position of the hit; ``inf`` where none.
    """

    distance: np.ndarray = field(repr=False)
    triangle: np.ndarray = field(repr=False)
    point: np.ndarray = field(repr=False)

    @property
    def hit(self) -> np.ndarray:
        """Bool (n,): the rays that hit something."""
        return self.triangle >= 0


class RayScene:
    """A triangle mesh ready for ray queries.

    Parameters
    ----------
    vertices : (n, 3) float array, world space.
    triangles : (m, 3) int array of vertex indices.
    backend : {"auto", "embree", "numpy"} or a callable
        ``"auto"`` uses Embree when embreex imports, else NumPy. ``"embree"`` without embreex
        is an error (say ``"numpy"`` or install embreex). A callable ``engine(corners)``, given
        the (k, 3, 3) float64 corners of the kept triangles, returns an object whose
        ``first_hit(origins, unit_directions, tmax)`` gives ``(distance (n,), triangle (n,))``
        with ``inf`` / -1 for misses: another engine behind the same call (the add-on passes
        Blender's BVH tree where embreex has no wheel).

    Attributes
    ----------
    backend : str, ``"embree"`` or ``"numpy"``, the engine in use.
    skipped_triangles : int, triangles left out by the triangle policy (zero area, or a NaN
        or infinite corner: :func:`core.voxels.mesh.clean_mesh`); they cannot be hit.

    Notes
    -----
    Triangles are two-sided. A ray hits where ``0 <= t <= tmax``. Skipped triangles are left
    out of every engine, so none reports them.

    Examples
    --------
    >>> import numpy as np
    >>> scene = RayScene([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], backend="numpy")
    >>> hit = scene.first_hit([[0.2, 0.2, 1.0], [5, 5, 1]], [[0, 0, -2], [0, 0, -1]])
    >>> hit.distance.tolist(), hit.triangle.tolist()
    ([1.0, inf], [0, -1])
    """

    def __init__(self, vertices, triangles, backend="auto"):
        if not callable(backend) and backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS} or an engine factory; got {backend!r}")
        mesh = clean_mesh(vertices, triangles)
        self.skipped_triangles = mesh.skipped
        self._kept = mesh.kept  # engine triangle -> caller's triangle index
        self._corners = mesh.vertices[mesh.triangles]  # (k, 3, 3) float64
        if backend == "auto":
            backend = "embree" if embree_available() else "numpy"
        if backend == "embree" and not embree_available():
            raise ValueError("backend='embree' needs the embreex package, which does not import here; "
                             "use backend='numpy' or 'auto'")
        if callable(backend):
            self._engine = backend(self._corners)
            self.backend = getattr(self._engine, "name", "custom")
        else:
            self._engine = _EmbreeEngine(self._corners) if backend == "embree" else _NumpyEngine(self._corners)
            self.backend = backend

    def first_hit(self, origins, directions, tmax=None) -> RayHits:
        """The nearest hit of each ray.

        Parameters
        ----------
        origins, directions : (n, 3) float arrays, world space; directions need not be unit
            length but must not be zero.
        tmax : None, float or (n,) floats
            Largest distance (world units) to look along each ray; ``None`` is unbounded.

        Returns
        -------
        RayHits
        """
        o, d, tmax = _as_rays(origins, directions, tmax)
        if len(o) == 0:
            return RayHits(np.zeros(0), np.zeros(0, np.int64), np.zeros((0, 3)))
        dist, tri = self._engine.first_hit(o, d, tmax)
        tri = np.where(tri >= 0, self._kept[np.maximum(tri, 0)], -1)
        point = np.where(tri[:, None] >= 0, o + d * np.where(np.isfinite(dist), dist, 0)[:, None], np.inf)
        return RayHits(distance=dist, triangle=tri, point=point)

    def occluded(self, origins, directions, tmax=None) -> np.ndarray:
        """Bool (n,): the rays that hit something within ``tmax`` (a visibility test)."""
        return self.first_hit(origins, directions, tmax).hit


def _as_rays(origins, directions, tmax):
    o = np.asarray(origins, dtype=np.float64)
    d = np.asarray(directions, dtype=np.float64)
    if o.ndim != 2 or o.shape[1] != 3:
        raise ValueError(f"ray origins must be an (n, 3) array; got shape {o.shape}")
    if d.shape != o.shape:
        raise ValueError(f"ray directions must have the origins' shape {o.shape}; got {d.shape}")
    if not (np.isfinite(o).all() and np.isfinite(d).all()):
        raise ValueError("ray origins and directions must be finite numbers (found NaN or infinity)")
    length = np.linalg.norm(d, axis=1)
    if (length == 0).any():
        raise ValueError(f"{int((length == 0).sum())} ray direction(s) have zero length")
    d = d / length[:, None]
    if tmax is None:
        tmax = np.full(len(o), np.inf)
    else:
        tmax = np.broadcast_to(np.asarray(tmax, dtype=np.float64), (len(o),)).copy()
        if np.isnan(tmax).any() or (tmax < 0).any():
            raise ValueError("tmax must be a non-negative distance (or None for unbounded)")
    return o, d, tmax


def _numpy_first_hit(corners, o, d, tmax):
    """Two-sided Möller-Trumbore in float64, blocks of rays x triangles."""
    a = corners[:, 0]
    e1 = corners[:, 1] - a
    e2 = corners[:, 2] - a
    n_rays, n_tris = len(o), len(a)
    dist = np.full(n_rays, np.inf)
    tri = np.full(n_rays, -1, np.int64)
    tri_step = max(1, min(n_tris, _PAIRS_PER_BLOCK))
    ray_step = max(1, _PAIRS_PER_BLOCK // tri_step)
    for r0 in range(0, n_rays, ray_step):
        rs = slice(r0, r0 + ray_step)
        ro, rd = o[rs, None, :], d[rs, None, :]
        best = np.full(len(o[rs]), np.inf)
        best_tri = np.full(len(o[rs]), -1, np.int64)
        for t0 in range(0, n_tris, tri_step):
            ts = slice(t0, t0 + tri_step)
            p = np.cross(rd, e2[None, ts])
            det = (e1[None, ts] * p).sum(-1)
            ok = det != 0
            inv = np.divide(1.0, det, out=np.zeros_like(det), where=ok)
            s = ro - a[None, ts]
            u = (s * p).sum(-1) * inv
            q = np.cross(s, e1[None, ts])
            v = (rd * q).sum(-1) * inv
            t = (e2[None, ts] * q).sum(-1) * inv
            ok &= (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & (t <= tmax[rs, None])
            t = np.where(ok, t, np.inf)
            j = np.argmin(t, axis=1)
            tj = t[np.arange(len(j)), j]
            better = tj < best
            best[better] = tj[better]
            best_tri[better] = j[better] + t0
        dist[rs], tri[rs] = best, best_tri
    return dist, tri


class _NumpyEngine:
    """The exact float64 engine, everywhere NumPy runs."""

    def __init__(self, corners):
        self.corners = corners

    def first_hit(self, o, d, tmax):
        return _numpy_first_hit(self.corners, o, d, tmax)


class _EmbreeEngine:
    """Embree scene on a unit-scaled float32 copy of the mesh (precision independent of units)."""

    def __init__(self, corners):
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh

        lo, hi = corners.reshape(-1, 3).min(0), corners.reshape(-1, 3).max(0)
        self.centre = (lo + hi) / 2
        self.scale = 1.0 / max(float((hi - lo).max()) / 2, np.finfo(np.float64).tiny)
        self.scene = rtcore_scene.EmbreeScene()
        local = ((corners - self.centre) * self.scale).astype(np.float32)
        TriangleMesh(self.scene, local)

    def first_hit(self, o, d, tmax):
        local_o = ((o - self.centre) * self.scale).astype(np.float32)
        far = np.minimum(tmax * self.scale, np.float32(1e37)).astype(np.float32)
        res = self.scene.run(local_o, d.astype(np.float32), dists=far, output=1)
        tri = res["primID"].astype(np.int64)
        hit = res["geomID"] >= 0
        tri[~hit] = -1
        dist = np.where(hit, res["tfar"].astype(np.float64) / self.scale, np.inf)
        return dist, tri
