import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import core

# core.render.portalpath defines a Mitsuba class: core.render.mitsuba.register() imports it once
# a variant is set (tests/render runs its examples and the rest)
MODULES = sorted(m.name for m in pkgutil.walk_packages(core.__path__, "core.") if m.name != "core.render.portalpath")
WITH_EXAMPLES = ("core.analysis.distance", "core.analysis.opening", "core.analysis.labeling",
                 "core.analysis.portals", "core.analysis.pipeline", "core.voxels.voxelize", "core.voxels.mesh",
                 "core.voxels.reachable", "core.rays.triangles", "core.budget", "core.io.polygons",
                 "core.scenes.synthetic")


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    result = doctest.testmod(importlib.import_module(name))
    assert result.failed == 0
    assert result.attempted > 0 or name not in WITH_EXAMPLES


def test_result_contract():
    rng = np.random.default_rng(0)
    s = rng.random((10, 9, 8)) < 0.2
    res = core.analyze(s, merge=0)
    for name in ("distance", "opening", "forest", "opening_labels", "region_roots", "labels"):
        assert getattr(res, name).shape == s.shape
    assert res.distance.dtype.kind in "ui" and res.opening.dtype.kind in "ui"
    assert res.forest.dtype == np.int64
    for name in ("opening_labels", "region_roots", "labels"):
        assert getattr(res, name).dtype == np.int32
    assert isinstance(res.portals, tuple)
    with pytest.raises(AttributeError):
        res.labels = None  # frozen


def test_no_scene_voxel_with_empty_border_is_refused():
    with pytest.raises(ValueError, match="no scene voxel"):
        core.analyze(np.zeros((4, 4, 4), bool), border="empty")


def test_no_scene_voxel_with_solid_border_is_one_region():
    res = core.analyze(np.zeros((6, 5, 4), bool), border="solid")
    assert res.labels.min() >= 1 and res.stats["regions"] >= 1


def test_no_empty_voxel_gives_empty_results():
    res = core.analyze(np.ones((3, 4, 5), bool))
    assert res.portals == () and res.regions == ()
    assert not res.labels.any() and not res.opening.any() and not res.distance.any()


@pytest.mark.parametrize("bad, err, match", [
    (np.zeros((4, 4), bool), ValueError, "3-D"),
    (np.zeros((4, 0, 4), bool), ValueError, "empty axis"),
    (np.full((2, 2, 2), 0.5), ValueError, "other than 0 and 1"),
    (np.full((2, 2, 2), np.nan), ValueError, "NaN"),
    (np.array([[["a"]]]), TypeError, "boolean"),
])
def test_bad_grids_get_clear_errors(bad, err, match):
    with pytest.raises(err, match=match):
        core.analyze(bad, merge=0)


def test_bad_border_is_refused():
    with pytest.raises(ValueError, match="border"):
        core.analyze(np.ones((2, 2, 2), bool), border="wrap")


def test_integer_grids_and_views_are_read_as_booleans():
    rng = np.random.default_rng(1)
    s = rng.random((8, 10, 12)) < 0.2
    ref = core.analyze(s, merge=0)
    as_int = core.analyze(s.astype(np.uint8), merge=0)
    view = core.analyze(np.asfortranarray(s)[:, :, :], merge=0)
    strided = core.analyze(np.repeat(s, 2, axis=0)[::2], merge=0)
    for other in (as_int, view, strided):
        np.testing.assert_array_equal(other.labels, ref.labels)


def test_one_voxel_grids():
    assert core.analyze(np.ones((1, 1, 1), bool)).regions == ()
    res = core.analyze(np.zeros((1, 1, 1), bool), border="solid")
    assert res.labels.tolist() == [[[1]]] and res.portals == ()
