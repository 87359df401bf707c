"""core.ray_bundle: the add-on's ray bundle as one core call (sample, trace, count)."""

import numpy as np
import pytest
from test_sampling import centre, concave_l, rooms, voxel_mesh

import core


@pytest.fixture(scope="module")
def two_rooms():
    return rooms()


def test_the_bundle_is_the_samplers_rays_and_the_tracers_counts(two_rooms):
    g, res, scene = two_rooms
    o = centre(g, 3, 2, 6)
    nrm = np.array([0, 0, 1.0])
    for strategy, rays in (("portal", core.sample_portal_rays(res, o, 150, scene=scene, seed=3)),
                           ("local", core.sample_local_rays(res, o, 150, seed=3)),
                           ("hemisphere", core.sample_local_rays(res, o, 150, normal=nrm, hemisphere="uniform",
                                                                 seed=3))):
        b = core.ray_bundle(res, scene, o, 150, strategy=strategy, normal=nrm, seed=3)
        np.testing.assert_array_equal(b.rays.directions, rays.directions)
        np.testing.assert_array_equal(b.rays.pdf, rays.pdf)
        out = core.trace_outcomes(res, scene, rays)
        np.testing.assert_array_equal(b.outcomes.outcome, out.outcome)
        assert b.stats == out.summary(strategy, scene.backend)
    assert (b.rays.directions @ nrm).min() >= 0
    portal = core.ray_bundle(res, scene, o, 150, seed=3)
    local = core.ray_bundle(res, scene, o, 150, strategy="local", seed=3)
    assert portal.stats["fraction_left"] == 1.0 > local.stats["fraction_left"]


def test_the_bundle_says_when_the_origin_is_in_a_shadow():
    solid, g, res = concave_l()
    scene = core.RayScene(*voxel_mesh(solid, g.origin, 1.0))
    with pytest.warns(core.ShadowWarning):
        b = core.ray_bundle(res, scene, centre(g, 3, 12, 3), 100, seed=9)
    assert b.stats["shadow"] is True and not b.rays.visible.any()
    assert "shadow" not in core.ray_bundle(res, scene, centre(g, 8, 3, 3), 100, seed=9).stats


def test_the_bundle_refuses_clearly(two_rooms):
    g, res, scene = two_rooms
    with pytest.raises(ValueError, match="not in the empty space"):
        core.ray_bundle(res, scene, [-100.0, 0, 0], 10)
    with pytest.raises(ValueError, match="not in the empty space"):
        core.ray_bundle(res, scene, centre(g, 0, 0, 0), 10)
    with pytest.raises(ValueError, match="strategy"):
        core.ray_bundle(res, scene, centre(g, 3, 3, 3), 10, strategy="bdpt")
    with pytest.raises(ValueError, match="normal"):
        core.ray_bundle(res, scene, centre(g, 3, 3, 3), 10, strategy="hemisphere")
