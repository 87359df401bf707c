"""core.sample_rays, the earlier sampler kept for one release: it warns, and it gives the rays of
core.sample_local_rays / core.sample_portal_rays called with the same values (its earlier
defaults, ``visibility=False`` among them)."""

import warnings

import numpy as np
import pytest

import core
from core.scenes import samples


@pytest.fixture(scope="module")
def ajar():
    s = samples.ajar_door()
    ex = core.extract(s.vertices, s.triangles, core.Settings(narrowest_opening=s.narrowest_passage))
    return s, ex.analysis, core.RayScene(s.vertices, s.triangles)


def _same(a, b):
    for name in ("origins", "directions", "pdf", "portal", "points", "visible"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.region, a.strategy) == (b.region, b.strategy)


def _earlier(*args, **kwargs):
    with pytest.warns(DeprecationWarning, match="sample_local_rays or core.sample_portal_rays"):
        return core.sample_rays(*args, **kwargs)


def test_the_alias_warns_and_gives_the_new_functions_rays(ajar):
    s, res, scene = ajar
    o, main = s.points["back_room"], s.points["main_room"]
    cases = [
        (dict(seed=1), core.sample_local_rays, dict(seed=1)),
        (dict(normal=[0, 0.3, 1.0], hemisphere="uniform", seed=2), core.sample_local_rays,
         dict(normal=[0, 0.3, 1.0], hemisphere="uniform", seed=2)),
        (dict(strategy="portal", seed=3), core.sample_portal_rays, dict(visibility=False, seed=3)),
        (dict(strategy="portal", weight="solid_angle", seed=3), core.sample_portal_rays,
         dict(visibility=False, weight="solid_angle", seed=3)),
        (dict(strategy="portal", portal=0, visibility="auto", seed=4), core.sample_portal_rays,
         dict(aim=0, visibility="auto", seed=4)),
        (dict(strategy="portal", target=main, hop=2, route_by="portals", seed=5), core.sample_portal_rays,
         dict(aim=core.Route(main, hop=2, by="portals"), visibility=False, seed=5)),
        (dict(strategy="portal", target=main, visibility="through", scene=scene, seed=6), core.sample_portal_rays,
         dict(aim=main, scene=scene, seed=6)),
        (dict(strategy="portal", visibility="through", subdivide=2, beyond=1.0, seed=7), core.sample_portal_rays,
         dict(visibility=core.Through(subdivide=2, beyond=1.0), seed=7)),
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", core.ShadowWarning)
        for old, new, kw in cases:
            _same(_earlier(res, o, 64, **old), new(res, o, 64, **kw))
        # positionally, as the earlier signature was called
        _same(_earlier(res, o, 64, "portal", None, main, True, 8),
              core.sample_portal_rays(res, o, 64, aim=main, visibility=True, seed=8))


def test_the_earlier_default_differs_from_the_new_one(ajar):
    """From the back room the door's wedge hides part of the doorway: the earlier default aims at
    all of it, the new one at what the origin sees through."""
    s, res, scene = ajar
    o, main = s.points["back_room"], s.points["main_room"]
    goal = res.region_at(main)
    earlier = _earlier(res, o, 128, "portal", target=main, scene=scene, seed=0)
    new = core.sample_portal_rays(res, o, 128, aim=main, scene=scene, seed=0)
    reach = [core.trace_outcomes(res, scene, r).reach_rate(goal) for r in (earlier, new)]
    assert reach[1] > reach[0] + 0.1


def test_the_alias_checks_as_before(ajar):
    s, res, _ = ajar
    o, main = s.points["back_room"], s.points["main_room"]
    with pytest.raises(ValueError, match="strategy"):
        _earlier(res, o, 5, strategy="bdpt")
    with pytest.raises(ValueError, match="not both"):
        _earlier(res, o, 5, strategy="portal", portal=0, target=main)
    with pytest.raises(ValueError, match="route_by"):
        _earlier(res, o, 5, strategy="portal", target=main, route_by="x")
    with pytest.raises(ValueError, match="apply to strategy='portal' only"):
        _earlier(res, o, 5, target=main)
    with pytest.raises(ValueError, match="subdivide"):
        _earlier(res, o, 5, strategy="portal", subdivide=0)
