"""The nook under a table is a region of its own (core/analysis/headroom.py, LowNooks).

On the generated family of core/scenes/nooks.py (random rooms and tables, with and without
aprons): wherever the table is lower than half the room and open on two sides or more, the
point under it and a point high in the room lie in different regions at the default merge, at
every resolution tested. Hand-made grids check the rule's other half: a low hatch in a wall
(open on two sides, the whole wall over it) is still a passage, and the thin-ceiling count.
"""

import numpy as np
import pytest

import core
from core.analysis.headroom import thin_ceiling_counts
from core.scenes import nooks


@pytest.mark.parametrize("seed", range(8))
def test_the_nook_under_a_low_table_open_on_two_sides_is_a_region(seed):
    scene = nooks.random_table_room(np.random.default_rng(seed))
    assert scene.height_share < 0.5 and scene.open_sides >= 2  # the family's range: every case counts
    for resolution in (96, 160, 256):
        res = core.extract(scene.vertices, scene.triangles, core.Settings(resolution=resolution)).analysis
        assert res.region_at(scene.under) != res.region_at(scene.room), resolution


def test_the_sample_table_1_6_by_0_9_m_at_0_75_m():
    """The case that joined the room at every resolution: now apart at each one."""
    scene = nooks.table_room()
    for resolution in (96, 128, 192, 224, 256):
        res = core.extract(scene.vertices, scene.triangles, core.Settings(resolution=resolution)).analysis
        assert res.region_at(scene.under) != res.region_at(scene.room), resolution


def _room(shape):
    s = np.ones(shape, bool)
    s[1:-1, 1:-1, 1:-1] = False
    return s


def test_a_low_hatch_between_two_rooms_is_no_nook():
    """A hatch in a wall, open on two sides but with the whole wall over it, is a passage."""
    s = _room((25, 13, 13))
    s[12] = True
    s[12, 5:8, 2:5] = False
    res = core.analyze(s)
    assert res.labels[5, 6, 6] != res.labels[19, 6, 6]
    assert res.labels[12, 6, 3] in (res.labels[5, 6, 6], res.labels[19, 6, 6])


def test_thin_ceilings_are_counted_under_a_table_top_not_under_a_wall():
    lab = np.zeros((1, 1, 12), np.int32)
    lab[0, 0, 1:4] = 1   # under a table top one voxel thick (z 4), the room above it
    lab[0, 0, 5:11] = 2
    assert thin_ceiling_counts(lab, 2, 1).tolist() == [0, 3, 0]
    lab[0, 0, 5:7] = 0   # the top now three voxels thick: thicker than the depth
    assert thin_ceiling_counts(lab, 2, 1).tolist() == [0, 0, 0]
    assert thin_ceiling_counts(lab, 2, 3).tolist() == [0, 3, 0]
