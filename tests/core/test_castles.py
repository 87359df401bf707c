"""Castles of low rooms joined by wide arches (core/scenes/castles.py): where the regions hold.

Under a low ceiling the ball in a wide arch is nearly as large as the rooms', so the arch is no
narrowing of the opening map; what tells the rooms apart is the lintel over the arch. Measured on
16 random castles at 96-256 (816 arches): 23 joined their rooms, every one under a lintel less
than about 2 voxels deep (0.9-1.9 voxels, and one joined through its neighbours). So: where
every lintel is at least 2 voxels deep, every room is a region of its own; under a shallower
lintel the paper's regions already join the two rooms (no portal between them: the strict xfail
below names the case), which no merge step can undo.
"""

import numpy as np
import pytest

import core
from core.scenes import castles


def _apart(scene, resolution):
    res = core.extract(scene.vertices, scene.triangles, core.Settings(resolution=resolution)).analysis
    return len({res.region_at(p) for p in scene.rooms.values()}), res


def test_a_castle_is_closed_and_its_rooms_are_joined_by_its_arches():
    c = castles.castle()
    assert len(c.rooms) == 6 and c.narrowest == pytest.approx(0.7 * 4.5) and c.lintel == 0.4
    grid = core.voxelize(c.vertices, c.triangles, resolution=128)
    import cc3d
    comp = cc3d.connected_components(~grid.solid, connectivity=6)
    held = {int(comp[tuple(grid.to_voxel(p))]) for p in c.rooms.values()}
    assert len(held) == 1 and 0 not in held  # one space through the arches
    assert comp[0, 0, 0] not in held  # sealed from the air around it


@pytest.mark.parametrize("seed", range(8))
def test_every_room_is_a_region_where_every_lintel_is_two_voxels_deep(seed):
    scene = castles.random_castle(np.random.default_rng(seed))
    tried = 0
    for resolution in (128, 192, 256):
        if scene.lintel / core.voxelize(scene.vertices, scene.triangles, resolution=resolution).voxel_size < 2:
            continue
        tried += 1
        count, _ = _apart(scene, resolution)
        assert count == len(scene.rooms), resolution
    assert tried >= 1  # every seed is checked at 256 at least


@pytest.mark.xfail(strict=True, reason="a lintel 1.7 voxels deep: the paper's regions join the rooms under it "
                   "(no portal, so no merge step to judge); docs/regions.md, 'Castles'")
def test_rooms_under_a_lintel_under_two_voxels_deep():
    scene = castles.random_castle(np.random.default_rng(7))  # two arches with 0.27 m lintels, 1.7 voxels at 160
    count, res = _apart(scene, 160)
    assert count == len(scene.rooms)
