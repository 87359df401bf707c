"""core.rays.visibility and core.rays.pdf: sampling on the parts of portal faces the origin sees
through, and the solid-angle pdf of what is sampled (checked against brute force, against the
sphere and against a histogram of the sampled directions).

Small hand-made grids (test_sampling's rooms); the scene's triangles are the boxes of its scene
voxels, so the grid and the geometry agree exactly.
"""

import numpy as np
import oracles
import pytest
from test_sampling import centre, concave_l, rooms, voxel_mesh

import core
from core.rays import pdf, sampling, visibility


@pytest.fixture(scope="module")
def thick_door():
    """Two rooms joined by a 2 x 2 doorway through a wall 3 voxels thick: seen obliquely,
    the doorway's near face is in sight while its jambs hide part of the far side."""
    g, _, _ = rooms(widths=(10, 10), door=2)
    solid = g.solid.copy()
    wall = int(np.flatnonzero(solid[:, 4, 4])[1])     # the dividing wall's x
    solid[wall - 1:wall + 2, 1:-1, 1:-1] = True
    solid[wall - 1:wall + 2, 4:6, 4:6] = False
    grid = core.VoxelGrid(solid, g.origin, g.voxel_size)
    v, t = voxel_mesh(solid, grid.origin, grid.voxel_size)
    return grid, core.analyze(grid, merge=0), core.RayScene(v, t)


def _kept(res, o, scene, **kw):
    """The squares the 'through' sampler keeps and their probabilities, as sample_portal_rays builds them."""
    region = res.region_at(o)
    faces = sampling._portal_faces(res, sampling.choose_portals(res, o, region))
    c, a, area, owner = visibility.through_squares(res, o, faces, scene, **kw)
    prob = sampling._face_probabilities(o, (c, a, area, owner), np.ones(len(c), bool), "area")
    return c, a, np.sqrt(area), prob, faces


def test_subsquares_tile_their_face():
    c, a, s, f = visibility.subsquares(np.array([[1.0, 2.0, 3.0]]), np.array([0]), np.array([0.5]), 3)
    assert len(c) == 9 and np.all(f == 0) and np.allclose(s, 0.5 / 3)
    np.testing.assert_allclose(c[:, 0], 1.0)                       # in the face's plane
    np.testing.assert_allclose(c.mean(0), [1.0, 2.0, 3.0])
    assert np.abs(c[:, 1:] - [2.0, 3.0]).max() == pytest.approx(0.5 / 2 - 0.5 / 6)


def test_square_pdf_matches_the_brute_force_sum():
    """The per-plane lattice lookup gives the sum over every square of mixed sizes a ray crosses."""
    rng = np.random.default_rng(0)
    g0, vs = np.array([0.3, -1.0, 2.0]), 0.25
    faces = np.column_stack([rng.integers(0, 8, (60, 3)), rng.integers(0, 3, 60)])
    faces = np.unique(faces, axis=0)
    c = g0 + (faces[:, :3] + 0.5) * vs
    c[np.arange(len(faces)), faces[:, 3]] += 0.5 * vs
    whole, split = c[:30], c[30:]
    sub, sub_axis, sub_side, _ = visibility.subsquares(split, faces[30:, 3], np.full(len(split), vs), 4)
    centres = np.concatenate([whole, sub])
    axis = np.concatenate([faces[:30, 3], sub_axis])
    side = np.concatenate([np.full(30, vs), sub_side])
    prob = rng.random(len(centres))
    prob /= prob.sum()
    o = g0 + np.array([-0.7, 0.9, 1.1])
    d = sampling._sphere(rng, 3000)
    got = pdf.square_pdf(o, d, g0, centres, axis, side, prob)
    want = oracles.square_pdf(o, d, centres, axis, side, prob)
    assert (want > 0).sum() > 100                                     # the test sees crossings
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)


def test_through_keeps_the_part_of_the_door_seen_through(thick_door):
    g, res, scene = thick_door
    o = centre(g, 3, 2, 7) + 0.05
    c, a, side, prob, faces = _kept(res, o, scene, k=4, beyond=1.0)
    kept_area, total = (side ** 2).sum(), faces[2].sum()
    assert 0 < kept_area < 0.9 * total                               # a part, not all, nor none
    rays = core.sample_portal_rays(res, o, 400, visibility=core.Through(subdivide=4, beyond=1.0), scene=scene, seed=1)
    auto = core.sample_portal_rays(res, o, 400, visibility="auto", scene=scene, seed=1)
    through_out, auto_out = (core.trace_outcomes(res, scene, r) for r in (rays, auto))
    far = res.region_at(centre(g, 18, 4, 4))
    assert through_out.reach_rate(far) > max(0.9, auto_out.reach_rate(far) + 0.2)
    voxels = core.sample_portal_rays(res, o, 400, visibility=core.Through(subdivide=4, beyond=1.0),
                                     seed=1)                     # no triangles: the voxel walk
    assert core.trace_outcomes(res, scene, voxels).reach_rate(far) > 0.9


@pytest.mark.parametrize("subdivide", [1, 2, 4])
def test_through_pdf_integrates_to_one_over_the_sphere(thick_door, subdivide):
    g, res, scene = thick_door
    o = centre(g, 3, 2, 7) + 0.05
    c, a, side, prob, _ = _kept(res, o, scene, k=subdivide, beyond=1.0)
    u = sampling._sphere(np.random.default_rng(2), 400000)
    integral = 4 * np.pi * pdf.square_pdf(o, u, g.origin, c, a, side, prob).mean()
    assert integral == pytest.approx(1.0, rel=0.04)
    rays = core.sample_portal_rays(res, o, 20000, visibility=core.Through(subdivide=subdivide, beyond=1.0),
                                   scene=scene, seed=3)
    # E[1/pdf] over the sampled rays = the solid angle of the kept squares, measured by sphere rays
    hit = oracles.square_pdf(o, u, c, a, side, np.ones(len(c))) > 0
    assert np.mean(1 / rays.pdf) == pytest.approx(4 * np.pi * hit.mean(), rel=0.04)


def test_through_pdf_agrees_with_a_histogram_of_the_directions(thick_door):
    g, res, scene = thick_door
    o = centre(g, 3, 2, 7) + 0.05
    c, a, side, prob, _ = _kept(res, o, scene, k=4, beyond=1.0)
    n = 40000
    rays = core.sample_portal_rays(res, o, n, visibility=core.Through(subdivide=4, beyond=1.0), scene=scene,
                                   seed=4)
    # bins in (cos of the angle to the mean direction, azimuth): equal solid angle per bin
    axis = rays.directions.mean(0)
    axis /= np.linalg.norm(axis)
    t = np.cross(axis, [0, 0, 1.0])
    t /= np.linalg.norm(t)
    b = np.cross(axis, t)

    def bins(d):
        cz = d @ axis
        lo = np.quantile(rays.directions @ axis, 0.001)
        ci = np.clip(((cz - lo) / (1 - lo) * 6).astype(int), -1, 5)
        phi = np.arctan2(d @ b, d @ t)
        return np.where(cz >= lo, ci * 8 + ((phi + np.pi) / (2 * np.pi) * 8).astype(int) % 8, -1)

    seen = np.bincount(bins(rays.directions) + 1, minlength=49)[1:]
    # the expected counts: the pdf integrated over each bin with directions uniform in a cap
    # about the axis that holds every kept square (its corners are within it)
    corners = (c[:, None, :] + 0.5 * side[:, None, None] * np.array([[x, y, z] for x in (-1, 1)
                                                                     for y in (-1, 1) for z in (-1, 1)]))
    v = corners.reshape(-1, 3) - o
    cap = (v @ axis / np.linalg.norm(v, axis=1)).min()
    rng = np.random.default_rng(5)
    m = 1000000
    cz = rng.uniform(cap, 1.0, m)
    phi = rng.uniform(0, 2 * np.pi, m)
    r = np.sqrt(1 - cz * cz)
    u = cz[:, None] * axis + (r * np.cos(phi))[:, None] * t + (r * np.sin(phi))[:, None] * b
    w = 2 * np.pi * (1 - cap) * pdf.square_pdf(o, u, g.origin, c, a, side, prob) / m
    assert w.sum() == pytest.approx(1.0, rel=0.02)                  # the cap holds it all
    want = np.bincount(bins(u) + 1, weights=w, minlength=49)[1:] * n
    busy = want > 200
    assert busy.sum() >= 10
    assert np.all(np.abs(seen[busy] - want[busy]) < 4 * np.sqrt(want[busy]) + 0.02 * want[busy])


def test_through_falls_back_as_auto_does_where_nothing_is_seen_through():
    """From where no portal point is visible: every face, and the shadow warning."""
    solid, g, res = concave_l()
    hidden = centre(g, 3, 12, 3)
    with pytest.warns(core.ShadowWarning):
        auto = core.sample_portal_rays(res, hidden, 100, visibility="auto", seed=9)
    with pytest.warns(core.ShadowWarning):
        through = core.sample_portal_rays(res, hidden, 100, visibility="through", seed=9)
    np.testing.assert_array_equal(through.directions, auto.directions)
    np.testing.assert_array_equal(through.pdf, auto.pdf)


def test_through_options_are_checked():
    g, res, _ = rooms()
    o = centre(g, 3, 3, 3)
    with pytest.raises(ValueError, match="subdivide"):
        core.Through(subdivide=0)
    with pytest.raises(ValueError, match="subdivide"):
        core.Through(subdivide=2.5)
    with pytest.raises(ValueError, match="beyond"):
        core.Through(beyond=-1)
    with pytest.raises(ValueError, match="'through'"):
        core.sample_portal_rays(res, o, 5, visibility="all")
