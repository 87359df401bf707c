"""Headroom and lintels (core/analysis/headroom.py) on small hand-made grids: two rooms joined
by a wide opening stay apart under a lintel or when their heights differ, and merge without."""

import doctest

import numpy as np
import pytest

import core
import core.analysis.constriction
import core.analysis.headroom
from core.analysis.constriction import widest_gap_cut
from core.voxels.grid import border_values


def two_rooms(low=(8, 8), opening=(8, 8)):
    """Two closed rooms 10 x 10 voxels in plan, heights ``low`` (left, right), a one-voxel wall
    between them (x = 11) with an opening ``opening`` (width along y, height from the floor);
    returns (solid, a point in each room)."""
    h = max(low)
    s = np.ones((23, 12, h + 2), bool)
    s[1:11, 1:11, 1:1 + low[0]] = False
    s[12:22, 1:11, 1:1 + low[1]] = False
    w, z = opening
    y0 = 1 + (10 - w) // 2
    s[11, y0:y0 + w, 1:1 + z] = False
    return s, ((5.5, 5.5, 2.5), (16.5, 5.5, 2.5))


def apart(solid, points, merge=core.DEFAULT_MERGE):
    res = core.analyze(solid, merge=merge)
    return res.region_at(points[0]) != res.region_at(points[1])


def without_step_6(res):
    return core.region_hierarchy(res.paper_labels, res.opening, res.leaf_roots, res.leaf_portals,
                                 res.leaf_regions, outside=border_values(res.paper_labels))


def test_docstring_examples_run():
    for module in (core.analysis.headroom, core.analysis.constriction):
        result = doctest.testmod(module)
        assert result.attempted > 0 and result.failed == 0


def test_an_opening_under_a_lintel_is_a_boundary_and_the_same_opening_full_height_is_not():
    lintel, pts = two_rooms(opening=(8, 6))  # top 2 voxels below both 8-voxel ceilings
    full, _ = two_rooms(opening=(8, 8))
    assert apart(lintel, pts) and not apart(full, pts)
    base = core.analyze(lintel, merge=0)
    old = without_step_6(base)
    # without the lintel test, the ball and section ratios alone merge the two rooms
    old_lab = core.cut_hierarchy(old, core.DEFAULT_MERGE)[base.paper_labels]
    ijk = [base.grid.voxel_of(p) for p in pts]
    assert old_lab[ijk[0]] == old_lab[ijk[1]]
    assert base.hierarchy.level.max() >= core.analysis.headroom.LINTEL_LEVEL


def test_rooms_of_very_different_height_stay_apart_through_an_opening_as_wide_as_the_lower():
    solid, pts = two_rooms(low=(5, 14), opening=(10, 5))  # the lower room's whole end is open
    base = core.analyze(solid, merge=0)
    top = base.hierarchy.level.max()
    assert top >= 1 - 5 / 14 - 1e-9  # at least 1 - lower / higher
    assert apart(solid, pts)
    assert not apart(solid, pts, merge=min(1.0, top + 0.01))


def test_rooms_one_and_a_half_times_as_high_stay_apart_at_the_default_cut():
    """Heights 8 and 13 voxels (1.6 times): 1 - lower / higher is 0.38, under the default 0.45; the
    headroom step's floor (HEADROOM_LEVEL, 0.5) keeps them apart there, and a higher cut joins them."""
    solid, pts = two_rooms(low=(8, 13), opening=(10, 8))  # the lower room's whole end is open
    assert 1 - 8 / 13 < core.DEFAULT_MERGE < core.analysis.headroom.HEADROOM_LEVEL
    assert apart(solid, pts)
    assert not apart(solid, pts, merge=core.analysis.headroom.HEADROOM_LEVEL + 0.01)
    assert core.analyze(solid, merge=0).hierarchy.level.max() == pytest.approx(core.analysis.headroom.HEADROOM_LEVEL)


def test_the_widest_gap_cut_lies_between_the_levels_of_the_window():
    lev = [0.0, 0.0, 0.2, 0.3, 0.31, 0.6, 0.95]
    t = widest_gap_cut(lev)
    assert t == pytest.approx((0.31 + 0.6) / 2)
    assert widest_gap_cut([0.0]) == 0.5  # no level inside: the window's middle
