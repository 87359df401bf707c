"""core.synthetic: the benchmark and demo scenes are what their docstrings say."""

import cc3d
import numpy as np
import pytest

import core
from core.scenes import samples
from core.scenes.synthetic import two_rooms


def _empty_parts(solid):
    return int(cc3d.connected_components(~solid, connectivity=6).max())


@pytest.mark.parametrize("n", [16, 48, 128])
def test_two_rooms_shape_shell_and_one_door(n):
    g = two_rooms(n, seed=1)
    assert g.shape == (n, n, n // 2) and g.dtype == bool
    for axis in range(3):
        assert np.take(g, 0, axis).all() and np.take(g, -1, axis).all()  # closed shell
    assert _empty_parts(g) == 1
    # the dividing wall: the inner x-planes that are almost all scene; closing them splits the rooms
    wall = [x for x in range(n // 4, 3 * n // 4) if g[x].mean() > 0.9]
    assert wall and max(wall) < 0.6 * n and min(wall) > 0.5 * n
    door = int((~g[wall[0]]).sum())
    assert 0 < door <= max(2, n // 32) * n // 2
    closed = g.copy()
    closed[wall] = True
    assert _empty_parts(closed) == 2


def test_two_rooms_is_deterministic_and_seeded():
    assert np.array_equal(two_rooms(64, seed=7), two_rooms(64, seed=7))
    assert not np.array_equal(two_rooms(64, seed=7), two_rooms(64, seed=8))


def test_two_rooms_refuses_tiny_grids():
    with pytest.raises(ValueError, match="n >= 16"):
        two_rooms(8)


def _rooms_joined(angle):
    s = samples.ajar_door(door_angle_deg=angle)
    g = core.voxelize(s.vertices, s.triangles, voxel_size=0.1, padding=0)
    parts = cc3d.connected_components(~g.solid, connectivity=6)
    back, main = (parts[tuple(g.to_voxel(s.points[k]))] for k in ("back_room", "main_room"))
    return g.shape, back > 0 and main > 0 and back == main


def test_ajar_door_is_the_papers_grid_and_joins_the_rooms_only_when_open():
    shape, joined = _rooms_joined(20.0)
    assert shape == (72, 118, 28) and joined  # the paper's Fig. 5 resolution
    assert not _rooms_joined(0.0)[1]
