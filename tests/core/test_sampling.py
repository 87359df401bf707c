"""core.sampling: local and portal strategies, their pdfs, the outcome of each ray.

Small hand-made grids only (a few thousand voxels); the scene's triangles are the closed boxes
of its scene voxels, so the grid and the geometry agree exactly.
"""

import numpy as np
import pytest

import core
from core.rays import outcomes, routes, sampling
from core.scenes import samples


def voxel_mesh(solid, origin, vs):
    """Closed boxes of the scene voxels (only those touching empty space, to stay small)."""
    pad = np.pad(solid, 1, constant_values=False)
    inner = pad[1:-1, 1:-1, 1:-1]
    touch = np.zeros_like(solid)
    for ax in range(3):
        for s in (1, -1):
            touch |= ~np.roll(pad, s, axis=ax)[1:-1, 1:-1, 1:-1]
    verts, tris = [], []
    for n, ijk in enumerate(np.argwhere(inner & touch)):
        v, t = samples.box(origin + ijk * vs, origin + (ijk + 1) * vs)
        verts.append(v)
        tris.append(t + 8 * n)
    return np.concatenate(verts), np.concatenate(tris)


def rooms(widths=(10, 10), door=2, shape_yz=(8, 8), vs=0.5):
    """Rooms in a row along x, closed by walls, joined by square doors of side ``door``."""
    ny, nz = shape_yz
    nx = sum(widths) + len(widths) + 1
    solid = np.ones((nx, ny + 2, nz + 2), bool)
    x = 1
    walls = []
    for w in widths:
        solid[x:x + w, 1:-1, 1:-1] = False
        x += w
        walls.append(x)
        x += 1
    c0, c1 = (ny + 2) // 2 - door // 2, (nz + 2) // 2 - door // 2
    for wx in walls[:-1]:
        solid[wx, c0:c0 + door, c1:c1 + door] = False
    g = core.VoxelGrid(solid, np.array([-1.0, 2.0, 0.5]), vs)
    v, t = voxel_mesh(solid, g.origin, vs)
    return g, core.analyze(g, merge=0), core.RayScene(v, t)  # the paper's portals, one per door face


def centre(g, i, j, k):
    return g.origin + (np.array([i, j, k]) + 0.5) * g.voxel_size


@pytest.fixture(scope="module")
def two_rooms():
    return rooms()


def test_local_sphere_is_uniform_with_constant_pdf(two_rooms):
    g, res, _ = two_rooms
    rays = core.sample_local_rays(res, centre(g, 5, 4, 4), 4000, seed=1)
    assert rays.origins.shape == rays.directions.shape == (4000, 3) and rays.pdf.shape == (4000,)
    np.testing.assert_allclose(np.linalg.norm(rays.directions, axis=1), 1)
    np.testing.assert_allclose(rays.pdf, 1 / (4 * np.pi))
    assert np.abs(rays.directions.mean(0)).max() < 0.05
    assert np.all(rays.portal == -1)


@pytest.mark.parametrize("hemisphere", ["cosine", "uniform"])
def test_local_hemisphere_from_a_surface_point(two_rooms, hemisphere):
    g, res, _ = two_rooms
    floor = centre(g, 5, 4, 1) - [0, 0, 0.5 * g.voxel_size]   # on the floor's top face
    nrm = np.array([0, 0, 1.0])
    rays = core.sample_local_rays(res, floor, 4000, normal=nrm, hemisphere=hemisphere, seed=2)
    cos = rays.directions @ nrm
    assert cos.min() >= 0
    want = cos / np.pi if hemisphere == "cosine" else np.full(4000, 1 / (2 * np.pi))
    np.testing.assert_allclose(rays.pdf, want)
    # E[cos / pdf] = integral of cos over the hemisphere = pi
    assert abs(np.mean(cos / rays.pdf) - np.pi) < 0.1


def test_portal_rays_go_through_the_chosen_portal(two_rooms):
    g, res, _ = two_rooms
    assert len(res.portals) >= 1
    o = centre(g, 3, 2, 6)
    for i, p in enumerate(res.portals):
        if res.region_at(o) not in p.regions:
            continue
        rays = core.sample_portal_rays(res, o, 500, aim=i, seed=3)
        assert np.all(rays.portal == i)
        c, axis, area = routes.portal_faces_world(p, g)
        # every sampled point lies on one of the portal's faces, and the ray aims at it
        d = np.abs(rays.points[:, None, :] - c[None])
        on_plane = d[np.arange(len(d))[:, None], np.arange(len(c))[None], axis[None]] < 1e-9
        inside = np.all(d <= 0.5 * g.voxel_size + 1e-9, axis=2)
        assert np.all((on_plane & inside).any(axis=1))
        v = rays.points - rays.origins
        np.testing.assert_allclose(rays.directions, v / np.linalg.norm(v, axis=1)[:, None])


def _hits_faces(o, d, c, axis, half):
    hit = np.zeros(len(d), bool)
    for f in range(len(c)):
        a = axis[f]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (c[f, a] - o[a]) / d[:, a]
        p = o + t[:, None] * d
        ok = (t > 0) & np.all(np.abs(p - c[f]) <= half + 1e-12, axis=1)
        hit |= ok
    return hit


@pytest.mark.parametrize("weight", ["area", "solid_angle"])
def test_portal_pdf_integrates_to_the_portals_solid_angle(two_rooms, weight):
    """E[1 / pdf] over portal rays on every face = solid angle of the portal seen from the origin."""
    g, res, _ = two_rooms
    o = centre(g, 2, 6, 2) + 0.13
    rays = core.sample_portal_rays(res, o, 20000, visibility=False, weight=weight, seed=4)  # the whole portal
    est = np.mean(1 / rays.pdf)
    faces = [routes.portal_faces_world(res.portals[i], g)
             for i in routes.portals_of(res, rays.region)]
    c = np.concatenate([f[0] for f in faces])
    axis = np.concatenate([f[1] for f in faces])
    u = sampling._sphere(np.random.default_rng(5), 200000)
    ref = 4 * np.pi * _hits_faces(o, u, c, axis, 0.5 * g.voxel_size).mean()
    assert est == pytest.approx(ref, rel=0.05)


@pytest.mark.parametrize("route_by", ["length", "portals"])
def test_target_aims_at_the_first_hop_of_the_route(route_by):
    g, res, _ = rooms(widths=(8, 8, 8), door=2)
    a = res.region_at(centre(g, 4, 4, 4))
    c = res.region_at(centre(g, 22, 4, 4))
    path = routes.route(res, a, c)
    assert path[0] == a and path[-1] == c and len(path) >= 3
    rays = core.sample_portal_rays(res, centre(g, 4, 4, 4), 200, aim=core.Route(centre(g, 22, 4, 4), by=route_by),
                                   seed=6)
    for i in np.unique(rays.portal):
        assert set(res.portals[i].regions) == {a, path[1]}


def test_outcomes_portal_rays_reach_the_next_room_local_rays_do_not(two_rooms):
    g, res, scene = two_rooms
    o = centre(g, 3, 2, 6)
    a = res.region_at(o)
    b = res.region_at(centre(g, 16, 4, 4))
    assert a != b
    rays = core.sample_portal_rays(res, o, 300, aim=centre(g, 16, 4, 4), seed=7)
    out = core.trace_outcomes(res, scene, rays)
    hop = routes.route(res, a, b)[1]
    assert out.exit_rate == 1.0 and np.all(out.first_region == hop)
    assert np.all(out.exit_portal == rays.portal)
    assert np.all(out.exit_distance <= out.distance)
    assert out.reach_rate(b) > 0.5
    local = core.trace_outcomes(res, scene, core.sample_local_rays(res, o, 300, seed=7))
    assert local.reach_rate(b) < 0.1
    assert np.all(local.hit_first | local.exited)


def test_walk_visits_the_voxels_a_dense_march_visits(two_rooms):
    g, res, _ = two_rooms
    rng = np.random.default_rng(8)
    shape, g0, vs = g.shape, g.origin, np.full(3, g.voxel_size)
    o = g0 + rng.random((50, 3)) * vs * np.array(shape)
    d = sampling._sphere(rng, 50)
    tend = np.full(50, 6.0)
    seen = [set() for _ in range(50)]

    def visit(idx, ijk, t_in):
        for r, v in zip(idx, map(tuple, ijk)):
            seen[r].add(v)
        return np.zeros(len(idx), bool)

    outcomes._walk(shape, g0, vs, o, d, tend, visit)
    for r in range(50):
        ts = np.linspace(0, 6.0, 20000)
        ijk = np.floor((o[r] + ts[:, None] * d[r] - g0) / vs).astype(int)
        ok = np.all((ijk >= 0) & (ijk < shape), axis=1)
        march = set(map(tuple, ijk[ok]))
        # the dense march can only miss corner-grazing voxels, never see extra ones
        assert march <= seen[r]
        assert len(seen[r] - march) <= 2


def concave_l():
    """An L-shaped room with a narrow niche at the end of its bar, analysed: ``(solid, grid, result)``."""
    solid = np.ones((18, 16, 7), bool)
    solid[1:14, 1:6, 1:6] = False      # bar of the L, along x
    solid[1:6, 1:15, 1:6] = False      # arm of the L, along y
    solid[14:17, 2:4, 2:4] = False     # a narrow niche at the end of the bar
    g = core.VoxelGrid(solid, np.zeros(3), 1.0)
    return solid, g, core.analyze(g)


def test_visibility_in_a_concave_region():
    """The paper's limitation: in an L-shaped region the niche's portal is round the corner."""
    solid, g, res = concave_l()
    v, t = voxel_mesh(solid, g.origin, 1.0)
    scene = core.RayScene(v, t)
    hidden, seen = centre(g, 3, 12, 3), centre(g, 8, 3, 3)
    assert res.region_at(hidden) == res.region_at(seen)
    with pytest.warns(core.ShadowWarning, match="shadow"):  # said, not silently aimed at a wall
        hidden_rays = core.sample_portal_rays(res, hidden, 200, visibility=False, seed=9)  # every face
    assert not hidden_rays.visible.any()
    plain = core.trace_outcomes(res, scene, hidden_rays)
    assert plain.exit_rate < 0.05                      # every portal point is hidden
    with pytest.raises(ValueError, match="visible"):
        core.sample_portal_rays(res, hidden, 200, visibility=True)
    for scene_arg in (None, scene):
        rays = core.sample_portal_rays(res, seen, 200, visibility=True, scene=scene_arg, seed=9)
        assert core.trace_outcomes(res, scene, rays).exit_rate == 1.0
        auto = core.sample_portal_rays(res, seen, 200, visibility="auto", scene=scene_arg, seed=9)
        np.testing.assert_array_equal(auto.directions, rays.directions)  # "auto" where something is visible
    with pytest.warns(core.ShadowWarning):  # "auto" where nothing is: every face, and the warning
        auto = core.sample_portal_rays(res, hidden, 200, visibility="auto", seed=9)
    np.testing.assert_array_equal(auto.directions, hidden_rays.directions)
    with pytest.raises(ValueError, match="visibility must be"):
        core.sample_portal_rays(res, seen, 5, visibility="yes")


def test_seed_reproduces(two_rooms):
    g, res, _ = two_rooms
    o = centre(g, 3, 2, 6)
    a = core.sample_portal_rays(res, o, 50, seed=11)
    b = core.sample_portal_rays(res, o, 50, seed=11)
    np.testing.assert_array_equal(a.directions, b.directions)


def test_clear_errors(two_rooms):
    g, res, _ = two_rooms
    with pytest.raises(ValueError, match="inside geometry"):
        core.sample_local_rays(res, centre(g, 0, 0, 0), 5)
    with pytest.raises(ValueError, match="outside the voxel grid"):
        core.sample_local_rays(res, [-100.0, 0, 0], 5)
    with pytest.raises(ValueError, match="inside geometry"):
        core.sample_portal_rays(res, centre(g, 0, 0, 0), 5)
    with pytest.raises(ValueError, match="hemisphere"):
        core.sample_local_rays(res, centre(g, 3, 3, 3), 5, normal=[0, 0, 1.0], hemisphere="half")
    with pytest.raises(ValueError, match="non-negative"):
        core.sample_local_rays(res, centre(g, 3, 3, 3), -1)
    with pytest.raises(ValueError, match="weight"):
        core.sample_portal_rays(res, centre(g, 3, 3, 3), 5, weight="volume")
    with pytest.raises(ValueError, match="aim must be"):
        core.sample_portal_rays(res, centre(g, 3, 3, 3), 5, aim=[1.0, 2.0])
    with pytest.raises(ValueError, match="aim must be"):
        core.sample_portal_rays(res, centre(g, 3, 3, 3), 5, aim="door")
    with pytest.raises(ValueError, match="Route.by"):
        core.Route(centre(g, 16, 4, 4), by="x")
    with pytest.raises(ValueError, match="portal must be an index"):
        core.sample_portal_rays(res, centre(g, 3, 3, 3), 5, aim=99)
    with pytest.raises(ValueError, match="origin's region"):
        core.sample_portal_rays(res, centre(g, 3, 3, 3), 5, aim=centre(g, 4, 4, 4))
    one = np.ones((6, 6, 6), bool)
    one[1:5, 1:5, 1:5] = False
    r1 = core.analyze(one)
    assert r1.stats["regions"] == 1
    with pytest.raises(ValueError, match="has no portal"):
        core.sample_portal_rays(r1, [2.5, 2.5, 2.5], 5)


def test_portal_rays_default_to_what_the_origin_sees_through(two_rooms):
    """The default visibility is "through", with its default options, against the given scene."""
    g, res, scene = two_rooms
    o = centre(g, 3, 2, 6)
    for kw in ({}, {"scene": scene}, {"aim": centre(g, 16, 4, 4), "scene": scene}):
        plain = core.sample_portal_rays(res, o, 200, seed=12, **kw)
        through = core.sample_portal_rays(res, o, 200, visibility="through", seed=12, **kw)
        options = core.sample_portal_rays(res, o, 200, visibility=core.Through(subdivide=4, beyond=2.0), seed=12, **kw)
        for r in (through, options):
            np.testing.assert_array_equal(plain.directions, r.directions)
            np.testing.assert_array_equal(plain.pdf, r.pdf)
