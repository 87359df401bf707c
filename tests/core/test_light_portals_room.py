"""The benchmark's one-window room (bench/light_portals_room.py): its one window is found and fitted.

The oracle is the generator's exact window rectangle (``passages["window"]``), as for the daylit
samples in test_light_portals.py: centre and every edge within one voxel, the normal into the room.
"""

import numpy as np
import pytest

import core
from bench import light_portals_room as room
from core.scenes import SAMPLE_NAMES
from core.scenes import daylit as sd


@pytest.mark.parametrize("resolution", [64, 128])
def test_the_window_is_found_within_a_voxel(resolution):
    sample = room.one_window_room()
    grid = core.voxelize(sample.vertices, sample.triangles, resolution=resolution)
    lp = core.light_portals(core.analyze(grid, border="empty"))
    vs = grid.voxel_size
    centre, normal, u, v = sd.passage_rectangle(sample, "window")
    assert len(lp.exterior) == 1 and lp.interior == (), (lp.exterior, lp.interior)
    r = lp.exterior[0]
    assert np.allclose(r.normal, normal) and normal[1] == 1.0     # into the room, away from the south wall
    half, half_r = np.abs(u) + np.abs(v), np.abs(r.u) + np.abs(r.v)
    assert np.all(np.abs(r.centre - centre) <= vs)
    assert np.all(np.abs((r.centre - half_r) - (centre - half)) <= vs)
    assert np.all(np.abs((r.centre + half_r) - (centre + half)) <= vs)
    lo, hi = sample.areas["room"]
    assert np.all(r.centre + 0.3 * r.normal > lo) and np.all(r.centre + 0.3 * r.normal < hi)


def test_the_issue_numbers_and_not_a_registered_sample():
    sample = room.one_window_room()
    lo, hi = sample.areas["room"]
    assert np.allclose(hi - lo, [6.0, 4.0, 3.0])                  # the issue's room, inside
    _, _, u, v = sd.passage_rectangle(sample, "window")
    assert np.allclose(2 * (np.abs(u) + np.abs(v)), [1.0, 0.0, 1.0])  # one 1 x 1 m window
    vlo, vhi = sample.bounds
    assert np.allclose(vhi - vlo - (hi - lo), 0.4)                # walls, floor, ceiling 0.2 m thick
    assert room.NAME not in SAMPLE_NAMES and room.NAME not in sd.DAYLIT_NAMES
    with pytest.raises(ValueError):
        sd.daylit_scene(room.NAME)
