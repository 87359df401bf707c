import grids
import numpy as np
import oracles
import pytest

import core


def _check(solid, border):
    d = core.chessboard_distance(solid, border=border)
    of = core.opening_forest(d)
    om, centres = oracles.opening(d)
    np.testing.assert_array_equal(of.opening, om)
    assert of.forest.dtype == np.int32 and of.forest.shape == solid.shape
    f = of.forest.reshape(-1)
    dd, oo = d.reshape(-1), om.reshape(-1)
    own = np.arange(f.size)
    root = oo == dd
    # Definition 7: roots point to themselves (and S voxels, where Ω = D = 0) ...
    np.testing.assert_array_equal(f[root], own[root])
    # ... every other voxel to the centre of a maximal ball of radius Ω(x) that contains it,
    # and the product's rule picks the nearest: smallest |dx|, then |dy|, then |dz|, each
    # tie going to the larger coordinate.
    nr = np.flatnonzero(~root)
    assert centres[nr, f[nr]].all()
    xyz = oracles.coords(solid.shape)
    expected = []
    for x in nr:
        c = xyz[np.flatnonzero(centres[x])]
        gap = np.abs(c - xyz[x])
        order = np.lexsort((-c[:, 2], gap[:, 2], -c[:, 1], gap[:, 1], -c[:, 0], gap[:, 0]))
        expected.append(np.ravel_multi_index(tuple(c[order[0]]), solid.shape))
    np.testing.assert_array_equal(f[nr], np.array(expected, dtype=np.int64))


@pytest.mark.parametrize("border", ["empty", "solid"])
def test_opening_and_forest_match_definitions_on_random_grids(border):
    n = 0
    for kind, solid in grids.cases(3000, seed=21 if border == "empty" else 22):
        if border == "empty" and not solid.any():
            continue
        _check(solid, border)
        n += 1
    assert n > 2500


def test_opening_on_larger_rooms():
    rng = np.random.default_rng(8)
    for _ in range(20):
        s = grids.make("rooms", rng, max_side=12)
        if s.any():
            _check(s, "empty")
        _check(s, "solid")


def test_pass_inputs_are_lipschitz_along_the_axes_still_to_sweep():
    """The fast passes rely on it: D, and each partial dilation along the axes not yet swept,
    change by at most 1 per step."""
    from core.analysis.opening import _dilate_axis

    rng = np.random.default_rng(4)
    for _ in range(300):
        s = grids.make(["noise", "rooms", "boxes"][_ % 3], rng, max_side=9)
        s.flat[0] = True
        rad = core.chessboard_distance(s).astype(np.int64)
        todo = [2, 1, 0]
        while todo:
            for a in todo:
                if rad.shape[a] > 1:
                    assert np.abs(np.diff(rad, axis=a)).max() <= 1
            axis = todo.pop(0)
            first = np.ascontiguousarray(np.moveaxis(rad, axis, 0), dtype=np.uint16)
            _dilate_axis(first, int(rad.max()))  # the radii are written over its input
            rad = np.moveaxis(first, 0, axis).astype(np.int64)


def test_opening_is_at_least_distance_and_zero_on_scene():
    rng = np.random.default_rng(9)
    s = rng.random((30, 25, 20)) < 0.05
    d = core.chessboard_distance(s)
    om = core.opening_forest(d).opening
    assert (om >= d).all()
    np.testing.assert_array_equal(om == 0, s)


def test_opening_of_a_box_room_is_its_half_width():
    s = np.ones((12, 9, 7), bool)
    s[1:-1, 1:-1, 1:-1] = False  # interior 10 x 7 x 5
    om = core.opening_forest(core.chessboard_distance(s)).opening
    assert set(np.unique(om[~s])) == {3}  # the largest cube fitting the 5-voxel axis has radius 3


def test_wide_keys_give_the_same_result(monkeypatch):
    """Grids with large balls or long axes use 32-bit keys; the small test grids never would,
    so force them here and check the same oracle."""
    import core.analysis.opening as op

    narrow = op._key_dtype
    monkeypatch.setattr(op, "_key_dtype", lambda n, rmax: (narrow(n, rmax)[0] + 14, np.uint32))
    n = 0
    for kind, solid in grids.cases(600, seed=23):
        if solid.any():
            _check(solid, "empty")
            n += 1
    assert n > 500
