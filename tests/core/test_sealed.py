"""Sealed pockets are not regions the user sees: :func:`keep_space` and ``Settings.space``."""

import numpy as np
import pytest

import core
from core.analysis.hierarchy import region_components
from core.scenes.samples import box
from core.voxels.reachable import connected_spaces, keep_space


def _room_with_hollow_column():
    """A closed 20 x 16 x 8 room (one-voxel walls) holding a hollow 2 x 2 column: the room's
    air, the column's sealed air, and the air outside the walls on the grid's border."""
    s = np.zeros((24, 20, 12), bool)
    s[1:-1, 1:-1, 1:-1] = True
    s[2:-2, 2:-2, 2:-2] = False  # the room
    s[6:10, 6:10, 2:-2] = True
    s[7:9, 7:9, 3:-3] = False  # inside the column
    return s


def test_the_largest_space_counts_and_the_sealed_are_counted():
    s = _room_with_hollow_column()
    kept, voxels, spaces = keep_space(s)
    room = np.zeros(s.shape, bool)
    room[2:-2, 2:-2, 2:-2] = True
    room[6:10, 6:10, 2:-2] = False
    assert (~kept == room).all()  # only the room's air is modelled
    assert spaces == 2 and voxels == int((~s).sum() - room.sum())


def test_a_closed_inside_counts_before_a_larger_outside():
    """A closed level in the void around it (a Quake map): the void is the largest space, yet
    the inside is what counts; a roofless building's pockets never outweigh the outside."""
    s = np.zeros((30, 30, 30), bool)
    s[3:27, 3:27, 3:27] = True
    s[4:26, 4:26, 4:26] = False  # 10,648 voxels inside, 13,176 around it
    kept, _, spaces = keep_space(s)
    assert (~kept).sum() == 22 ** 3 and spaces == 1
    s[4:26, 4:26, 26] = False  # the roof removed: one space, the outside
    kept, voxels, spaces = keep_space(s)
    assert voxels == spaces == 0
    s[4:26, 4:26, 4:26] = True
    s[10:12, 10:12, 10:12] = False  # a small sealed pocket never outweighs the outside
    kept, voxels, spaces = keep_space(s)
    assert voxels == 8 and spaces == 1 and not kept[0, 0, 0]


def test_a_seed_chooses_its_space():
    s = _room_with_hollow_column()
    kept, _, spaces = keep_space(s, [[7, 7, 4]])
    assert (~kept).sum() == 2 * 2 * (s.shape[2] - 6) and spaces == 2  # the column's inside, nothing else
    kept, _, _ = keep_space(s, [[7, 7, 4], [0, 0, 0]])  # and the outside
    assert not kept[0, 0, 0] and not kept[-1, -1, -1] and kept[3, 3, 3]


def test_the_air_the_border_cuts_off_is_one_outside():
    s = np.zeros((9, 6, 6), bool)
    s[4] = True  # a wall across the whole grid: two slabs of air, both on the border
    assert connected_spaces(s).max() == 1 and len(np.unique(connected_spaces(s))) == 2
    assert len(np.unique(connected_spaces(s, border="solid"))) == 3  # walled in, they are two
    kept, voxels, spaces = keep_space(s)
    assert (kept == s).all() and voxels == spaces == 0


def _mesh_room_with_hollow_column():
    parts = [box((0, 0, 0), (6, 5, 3)), box((2.5, 2, 0.2), (3.5, 3, 2.8))]
    v = np.concatenate([parts[0][0], parts[1][0]])
    t = np.concatenate([parts[0][1], parts[1][1] + 8])
    return v, t


def test_the_extraction_leaves_the_column_out_unless_asked():
    v, t = _mesh_room_with_hollow_column()
    inside_column = (3.0, 2.5, 1.5)
    ex = core.extract(v, t, core.Settings(resolution=40, merge=0))
    assert ex.stats["space"] == "reachable"
    assert ex.stats["sealed"]["spaces"] >= 2 and ex.stats["sealed"]["voxels"] > 0  # the column, the outside
    with pytest.raises(ValueError, match="inside geometry"):
        ex.analysis.region_at(inside_column)  # no region there: not in the overlay, objects or graph
    every = core.extract(v, t, core.Settings(resolution=40, merge=0, space="all"))
    assert ex.grid.solid.sum() == every.grid.solid.sum() + ex.stats["sealed"]["voxels"]
    assert every.stats["sealed"] == {"spaces": 0, "voxels": 0}
    column = every.analysis.region_at(inside_column)
    assert len(every.regions) > len(ex.regions)
    comp = region_components(len(every.regions), every.portals)  # no portal leads out of a pocket
    assert comp[column] != comp[every.analysis.region_at((1, 1, 1.5))]
    comp = region_components(len(ex.regions), ex.portals)
    assert len(set(comp[1:])) == 1  # what is modelled is one connected space


def test_space_is_checked_where_the_settings_are_made():
    with pytest.raises(ValueError, match="space must be one of"):
        core.Settings(space="sealed")
