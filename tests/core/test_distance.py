import grids
import numpy as np
import oracles
import pytest

import core


@pytest.mark.parametrize("border", ["empty", "solid"])
def test_distance_matches_definition_on_random_grids(border):
    checked = 0
    for kind, solid in grids.cases(3000, seed=11 if border == "empty" else 12):
        if border == "empty" and not solid.any():
            with pytest.raises(ValueError, match="no scene voxel"):
                core.chessboard_distance(solid, border=border)
            continue
        got = core.chessboard_distance(solid, border=border)
        assert got.shape == solid.shape
        np.testing.assert_array_equal(got, oracles.distance(solid, border), err_msg=kind)
        checked += 1
    assert checked > 2500


def test_distance_is_zero_exactly_on_scene():
    rng = np.random.default_rng(3)
    s = rng.random((20, 17, 9)) < 0.1
    d = core.chessboard_distance(s)
    np.testing.assert_array_equal(d == 0, s)


def test_distance_larger_grid_against_broadcast_oracle():
    rng = np.random.default_rng(5)
    s = rng.random((14, 12, 11)) < 0.01
    s[0, 0, 0] = True
    np.testing.assert_array_equal(core.chessboard_distance(s), oracles.distance(s))


def test_solid_border_bounds_distance_by_grid_size():
    s = np.zeros((9, 4, 30), bool)
    d = core.chessboard_distance(s, border="solid")
    assert d.max() == 2  # the thinnest axis (4 voxels) bounds it
