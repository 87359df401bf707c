"""core.io: polygons from analysis results: merging, portal and overlay rectangles, n-gons, colours."""

from types import SimpleNamespace

import numpy as np
import pytest

import core
from core.io import ngons as ngons_mod
from core.io import picture
from core.io import polygons as geometry


@pytest.mark.parametrize("seed", range(5))
def test_merge_covers_every_square_once(seed):
    rng = np.random.default_rng(seed)
    m = rng.random((3, 12, 9)) < 0.6
    key, u, v = np.nonzero(m)
    k, u0, v0, u1, v1 = geometry.merge_unit_squares(key, u, v)
    cover = np.zeros(m.shape, int)
    for a, b, c, d, e in zip(k, u0, v0, u1, v1):
        cover[a, b:d, c:e] += 1
    assert np.array_equal(cover, m.astype(int))
    assert len(k) < m.sum()


def test_full_rectangle_is_one_polygon():
    u, v = np.meshgrid(np.arange(5), np.arange(3), indexing="ij")
    k, *_ = geometry.merge_unit_squares(np.zeros(u.size), u.ravel(), v.ravel())
    assert len(k) == 1


def _two_rooms():
    s = np.zeros((11, 7, 7), bool)
    s[0] = s[-1] = True
    s[:, 0] = s[:, -1] = True
    s[:, :, 0] = s[:, :, -1] = True
    s[5] = True
    s[5, 3, 3] = False
    return s


def test_portal_and_overlay_areas():
    s = _two_rooms()
    res = core.analyze(core.VoxelGrid(s, np.array([1.0, 2, 3]), 0.5), border="solid")
    pp = geometry.portal_polygons(res)
    for i, p in enumerate(res.portals):
        assert pp.area[pp.group == i].sum() == pytest.approx(p.area * 0.25)
    corner = pp.corners.min(axis=(0, 1))
    assert np.all(corner >= [1.0, 2.0, 3.0])  # in the grid's world frame
    op = geometry.overlay_polygons(res)
    # every S-E face once: count them directly
    n = 0
    for a in range(3):
        lo = np.take(s, range(s.shape[a] - 1), axis=a)
        hi = np.take(s, range(1, s.shape[a]), axis=a)
        n += (lo != hi).sum()
    assert op.area.sum() == pytest.approx(n * 0.25)
    assert set(op.group) <= set(range(1, res.labels.max() + 1))
    # normals point into the empty voxel: centre + normal/4 voxel lands on E
    c = op.corners.mean(1)
    step = np.zeros_like(c)
    step[np.arange(len(c)), op.axis] = op.normal * 0.25 * 0.5
    ijk = np.floor((c + step - np.array([1.0, 2, 3])) / 0.5).astype(int)
    assert not s[ijk[:, 0], ijk[:, 1], ijk[:, 2]].any()
    assert np.array_equal(res.labels[ijk[:, 0], ijk[:, 1], ijk[:, 2]], op.group)
    # winding agrees with the normal
    n_geo = np.cross(op.corners[:, 1] - op.corners[:, 0], op.corners[:, 2] - op.corners[:, 0])
    assert np.all(np.sign(n_geo[np.arange(len(c)), op.axis]) == op.normal)


def test_region_colors_distinct_and_linear():
    c = picture.region_colours_linear(50)
    assert c.shape == (51, 4)
    assert len(np.unique(np.round(c[1:], 3), axis=0)) == 50
    srgb = picture.region_colours(50)[1:].astype(float) / 255
    assert np.all(c[1:, :3] <= srgb + 1e-6)  # linear light is darker than its sRGB code


def _inside(poly, pts):
    """Even-odd point in polygon (2-D)."""
    x, y = pts[:, 0][:, None], pts[:, 1][:, None]
    x0, y0 = poly[:, 0][None], poly[:, 1][None]
    x1, y1 = np.roll(poly[:, 0], -1)[None], np.roll(poly[:, 1], -1)[None]
    cross = ((y0 > y) != (y1 > y)) & (x < x0 + (y - y0) * (x1 - x0) / np.where(y1 == y0, 1, y1 - y0))
    return cross.sum(1) % 2 == 1


@pytest.mark.parametrize("seed", range(6))
def test_ngons_cover_every_square_once(seed):
    rng = np.random.default_rng(seed)
    m = rng.random((2, 10, 8)) < (0.5 + 0.1 * seed)
    key, u, v = np.nonzero(m)
    n = len(key)
    ng = ngons_mod.ngons_from_squares(key, u, v, (np.full(n, 2), key, np.ones(n, np.int64), key), (np.zeros(3), 1.0))
    assert ng.area.sum() == pytest.approx(n)
    cover = np.zeros(m.shape, int)
    starts = np.r_[0, np.cumsum(ng.sizes)]
    centres = np.stack(np.meshgrid(np.arange(10) + 0.5, np.arange(8) + 0.5, indexing="ij"), -1).reshape(-1, 2)
    for i in range(len(ng)):
        poly = ng.vertices[starts[i]:starts[i + 1]]
        k = int(poly[0, 2])
        cover[k] += _inside(poly[:, :2], centres).reshape(10, 8)
        # counter-clockwise (normal +z)
        x, y = poly[:, 0], poly[:, 1]
        assert np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)) > 0
    assert np.array_equal(cover, m.astype(int))
    assert len(ng) <= len(geometry.merge_unit_squares(key, u, v)[0])


def test_l_shape_is_one_polygon():
    u = np.array([0, 1, 2, 0, 0])
    v = np.array([0, 0, 0, 1, 2])
    z = np.zeros(5, np.int64)
    ng = ngons_mod.ngons_from_squares(z, u, v, (np.full(5, 2), z, -np.ones(5, np.int64), z), (np.zeros(3), 0.5))
    assert len(ng) == 1 and ng.sizes.tolist() == [6] and ng.area[0] == pytest.approx(5 * 0.25)


def _squares(polys, origin, size):
    """Every unit square the rectangles cover, as (axis, plane, u, v, normal, group) rows."""
    out = []
    for c, a, n, g in zip(polys.corners, polys.axis, polys.normal, polys.group):
        ua, va = [(1, 2), (2, 0), (0, 1)][a]
        q = np.rint((c - origin) / size).astype(int)
        plane = q[0, a]
        for u in range(q[:, ua].min(), q[:, ua].max()):
            for v in range(q[:, va].min(), q[:, va].max()):
                out.append((int(a), int(plane), u, v, int(n), int(g)))
    return out


@pytest.mark.parametrize("seed", range(40))
def test_overlay_rectangles_cover_every_scene_face_once_with_its_label(seed):
    """Oracle: every face between a scene voxel and a labelled empty voxel, by brute force,
    is covered by exactly one overlay rectangle, facing the empty voxel, with its label."""
    rng = np.random.default_rng(seed)
    shape = tuple(rng.integers(2, 9, 3))
    solid = rng.random(shape) < rng.uniform(0.2, 0.7)
    labels = np.where(solid, 0, rng.integers(1, 4, shape)).astype(np.int32)
    labels[rng.random(shape) < 0.1] = 0  # some empty voxels unlabelled: no face of theirs is drawn
    res = SimpleNamespace(grid=SimpleNamespace(solid=solid), labels=labels, origin=np.array([0.5, -1.0, 2.0]),
                          voxel_size=0.25)
    op = geometry.overlay_polygons(res)
    threaded = geometry.overlay_polygons(res, threads=3)
    assert all(np.array_equal(getattr(op, k), getattr(threaded, k)) for k in ("corners", "axis", "normal", "group"))
    got = _squares(op, res.origin, res.voxel_size)
    want = []
    for a in range(3):
        ua, va = [(1, 2), (2, 0), (0, 1)][a]
        for lo in np.argwhere(np.ones(shape, bool)):
            hi = lo.copy()
            hi[a] += 1
            if hi[a] >= shape[a]:
                continue
            for s_vox, e_vox, n in ((lo, hi, 1), (hi, lo, -1)):
                if solid[tuple(s_vox)] and labels[tuple(e_vox)] > 0:
                    want.append((a, int(hi[a]), int(lo[ua]), int(lo[va]), n, int(labels[tuple(e_vox)])))
    assert sorted(got) == sorted(want)  # sorted lists, not sets: a square covered twice fails


def _inside(ring, points):
    """Even-odd rule: which points lie inside the closed polygon ``ring``."""
    x0, y0 = ring[:, 0], ring[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    px, py = points[:, :1], points[:, 1:]
    crosses = ((y0 > py) != (y1 > py)) & (px < x0 + (py - y0) * (x1 - x0) / np.where(y1 == y0, 1, y1 - y0))
    return crosses.sum(1) % 2 == 1


_EDGES = ngons_mod._EDGES


def _trace_oracle(u, v):
    """Oracle, one set at a time: the boundary of a 4-connected set of unit squares at ``(u, v)`` as one counter-clockwise
    loop of corners (collinear corners dropped), or None if it has a hole or a pinch (two squares
    touching only at a corner), which one simple polygon cannot represent. The loop starts at its
    smallest corner (by u, then v)."""
    u = np.asarray(u, np.int64)
    v = np.asarray(v, np.int64)
    u0, v0 = int(u.min()), int(v.min())
    x, y = u - u0 + 1, v - v0 + 1
    span = int(y.max()) + 2
    img = np.zeros((int(x.max()) + 2, span), bool)
    img[x, y] = True
    # each edge of a square where the square beside it is empty, as the keys of its two corners
    # (corner (i, j) is the key (i - u0) * span + (j - v0))
    base = x * span + y - span - 1
    starts, ends = [], []
    for (du, dv), (a0, a1), (b0, b1) in _EDGES:
        free = base[~img[x + du, y + dv]]
        starts.append(free + (a0 * span + a1))
        ends.append(free + (b0 * span + b1))
    start, end = np.concatenate(starts), np.concatenate(ends)
    order = np.argsort(start, kind="stable")
    ordered = start[order]
    if (ordered[1:] == ordered[:-1]).any():
        return None  # pinch: two boundary edges leave one corner
    succ = order[np.searchsorted(ordered, end)].tolist()  # the edge that leaves each edge's end
    first = int(order[0])
    loop, i = [first], succ[first]
    while i != first:
        loop.append(i)
        i = succ[i]
    if len(loop) != len(start):
        return None  # more than one loop: a hole
    key = start[loop]
    ring = np.stack([key // span + u0, key % span + v0], 1)
    prev, after = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
    turn = ((ring[:, 0] - prev[:, 0]) * (after[:, 1] - ring[:, 1])
            != (ring[:, 1] - prev[:, 1]) * (after[:, 0] - ring[:, 0]))
    return ring[turn]



@pytest.mark.parametrize("seed", range(20))
def test_a_traced_loop_encloses_exactly_its_squares(seed):
    """ngons' boundary tracing on random 4-connected sets of squares: where the set has no hole and
    no pinch (two squares touching only at a corner) the loop is counter-clockwise, its area is the
    square count and every square's centre is inside it; otherwise the set is reported, with no loop."""
    import cc3d
    rng = np.random.default_rng(seed)
    for _ in range(25):
        m = rng.random(tuple(rng.integers(1, 8, 2))) < 0.75
        comp = cc3d.connected_components(m.astype(np.uint8), connectivity=4)
        if not comp.max():
            continue
        one = comp == 1
        pad = np.pad(one, 1)
        pinch = (pad[:-1, :-1] & pad[1:, 1:] & ~pad[1:, :-1] & ~pad[:-1, 1:]) | \
                (pad[1:, :-1] & pad[:-1, 1:] & ~pad[:-1, :-1] & ~pad[1:, 1:])
        hole = cc3d.connected_components((~pad).astype(np.uint8), connectivity=4).max() > 1
        u, v = np.nonzero(one)
        loops = ngons_mod._traced_loops(np.zeros(len(u), np.int64), u + 3, v - 2)
        if pinch.any() or hole:
            assert loops.bad.tolist() == [0] and len(loops.sizes) == 0
            continue
        assert loops.bad.size == 0 and loops.sizes.tolist() == [len(loops.u)]
        ring = np.stack([loops.u, loops.v], 1)
        x, y = ring[:, 0].astype(float), ring[:, 1].astype(float)
        assert 0.5 * (x @ np.roll(y, -1) - y @ np.roll(x, -1)) == pytest.approx(len(u)) == loops.area[0]
        assert _inside(ring.astype(float), np.stack([u + 3.5, v - 1.5], 1)).all()
        assert np.array_equal(ring, _trace_oracle(u + 3, v - 2))


@pytest.mark.parametrize("seed", range(10))
def test_loops_traced_at_once_are_the_oracle_s_component_by_component(seed):
    """Many keys traced together give, key by key, the one-set oracle's loop of each 4-connected
    component in the order of their smallest squares; a key where a component has a hole or a
    pinch, or where two touch at a corner, is reported instead, for ngons_from_squares to trace
    component by component (on 2000 random sets of keys)."""
    import cc3d
    rng = np.random.default_rng(seed)
    for _ in range(200):
        keys, us, vs, want = [], [], [], {}
        for k in sorted(rng.choice(40, rng.integers(1, 6), replace=False)):
            m = rng.random(tuple(rng.integers(1, 9, 2))) < rng.uniform(0.3, 1.0)
            if not m.any():
                continue
            du, dv = rng.integers(-5, 5, 2)
            comp = cc3d.connected_components(m.astype(np.uint8), connectivity=4)
            rings = [_trace_oracle(*(np.nonzero(comp == c) + np.array([[du], [dv]]))) for c in range(1, comp.max() + 1)]
            pad = np.pad(m, 1)  # two components touching at a corner: traced apart, as holed sets are
            touch = ((pad[:-1, :-1] & pad[1:, 1:] & ~pad[1:, :-1] & ~pad[:-1, 1:])
                     | (pad[1:, :-1] & pad[:-1, 1:] & ~pad[:-1, :-1] & ~pad[1:, 1:])).any()
            want[int(k)] = None if touch or any(r is None for r in rings) else rings
            u, v = np.nonzero(m)
            keys.append(np.full(len(u), k)), us.append(u + du), vs.append(v + dv)
        if not keys:
            continue
        order = rng.permutation(sum(len(k) for k in keys))
        key, u, v = (np.concatenate(x)[order] for x in (keys, us, vs))
        sort = np.argsort(key, kind="stable")
        loops = ngons_mod._traced_loops(key[sort], u[sort], v[sort])
        assert sorted(loops.bad.tolist()) == sorted(k for k, r in want.items() if r is None)
        start = np.r_[0, np.cumsum(loops.sizes)]
        got = {}
        for i, k in enumerate(loops.key.tolist()):
            got.setdefault(k, []).append(np.stack([loops.u, loops.v], 1)[start[i]:start[i + 1]])
        assert sorted(got) == sorted(k for k, r in want.items() if r is not None)
        for k, rings in got.items():
            assert len(rings) == len(want[k]) and all(np.array_equal(a, b) for a, b in zip(rings, want[k]))
