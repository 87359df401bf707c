"""Light portals snapped to the triangles (core/lights/snap.py): the generator's exact windows.

The oracle is the generator's rectangle of each opening (``passages``, on the wall's inner face).
The voxel fit is within a voxel of it (test_light_portals.py); with the scene's triangles every
edge and the plane must be exact to float32 precision on axis-aligned walls, wherever the grid
falls, and never more than a voxel from the voxel fit anywhere (turned walls, real scenes).
"""

import numpy as np
import pytest

import core
from bench import light_portals_room as room
from core.scenes import daylit as sd
from core.scenes.parts import box, merge_boxes

EXACT = 0.02  # voxels: float32 rays on a unit-scaled copy of the scene, far below a voxel


def _bounds(r):
    half = np.abs(r.u) + np.abs(r.v)
    return r.centre - half, r.centre + half


def _scenes():
    return [(sd.daylit(), sd.EXTERIOR["daylit"]), (sd.ajar_door_to_sky(), sd.EXTERIOR["ajar_door_to_sky"]),
            (room.one_window_room(), room.EXTERIOR)]


def _fit(sample, resolution, shift, offset):
    """Voxel fit and snapped fit of ``sample`` moved by ``shift``, its grid moved by ``offset`` voxels."""
    v = sample.vertices + np.asarray(shift)
    lo, hi = v.min(0), v.max(0)
    vs = float((hi - lo).max()) / resolution
    bounds = (lo - (1 + np.asarray(offset)) * vs, hi + vs)
    grid = core.voxelize(v, sample.triangles, voxel_size=vs, bounds=bounds)
    res = core.analyze(grid, border="empty")
    return grid, core.light_portals(res), core.light_portals(res, mesh=(v, sample.triangles))


def _error(r, truth, shift, vs):
    """Largest difference (voxels) of centre, low corner and high corner against ``truth``."""
    c, n, u, v = truth
    c = c + np.asarray(shift)
    half = np.abs(u) + np.abs(v)
    lo, hi = _bounds(r)
    return max(np.abs(r.centre - c).max(), np.abs(lo - (c - half)).max(), np.abs(hi - (c + half)).max()) / vs


@pytest.mark.parametrize("resolution", [64, 96, 128, 160])
@pytest.mark.parametrize("seed", range(3))
def test_snapped_windows_are_the_generator_rectangles(resolution, seed):
    rng = np.random.default_rng(seed)
    shift = rng.uniform(-0.5, 0.5, 3)                 # another rounding of the walls' ties
    offset = rng.uniform(0, 1, 3) if seed else np.zeros(3)   # the grid anywhere across the walls
    for sample, names in _scenes():
        grid, voxel, snapped = _fit(sample, resolution, shift, offset)
        vs = grid.voxel_size
        assert len(snapped.exterior) == len(voxel.exterior) == len(names)
        for name in names:
            truth = sd.passage_rectangle(sample, name)
            errs = [_error(r, truth, shift, vs) for r in snapped.exterior if np.allclose(r.normal, truth[1])]
            assert min(errs) <= EXACT, (sample.name, name, resolution, errs)
        # the voxel fit alone is not exact: the test would fail without the snapping
        worst = max(min(_error(r, sd.passage_rectangle(sample, n), shift, vs) for r in voxel.exterior
                        if np.allclose(r.normal, sd.passage_rectangle(sample, n)[1])) for n in names)
        assert worst > 5 * EXACT, (sample.name, resolution, worst)


def test_snapping_moves_nothing_more_than_a_voxel_on_turned_walls():
    """Walls turned 1 degree: no exact rectangle exists; the snapped one stays within a voxel of
    the voxel fit and of the window, its normal into the room."""
    a = np.radians(1.0)
    turn = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    sample = sd.daylit()
    v = sample.vertices @ turn.T
    grid = core.voxelize(v, sample.triangles, resolution=128)
    res = core.analyze(grid, border="empty")
    voxel, snapped = core.light_portals(res), core.light_portals(res, mesh=(v, sample.triangles))
    vs = grid.voxel_size
    assert len(snapped.exterior) == len(voxel.exterior) == 4
    for r, s in zip(voxel.exterior, snapped.exterior):
        assert np.array_equal(r.normal, s.normal) and r.portals == s.portals
        for x, y in zip(_bounds(r), _bounds(s)):
            assert np.all(np.abs(x - y) <= vs + 1e-9)
    for name in sd.EXTERIOR["daylit"]:
        c, n, u, w = sd.passage_rectangle(sample, name)
        c = turn @ c
        assert any(np.abs(s.centre - c).max() <= vs and s.normal @ (turn @ n) > 0.99 for s in snapped.exterior)


def test_a_shaft_is_snapped_at_its_mouth():
    """A room with a chimney: 1 x 1 m shaft through a 1 m stack on a roof (z = 3.2 .. 4.2)."""
    t, sx, sy, sz = 0.2, 5.0, 4.0, 3.2
    parts = [box((0, 0, 0), (sx, sy, t)), box((0, 0, t), (sx, t, sz)), box((0, sy - t, t), (sx, sy, sz)),
             box((0, t, t), (t, sy - t, sz)), box((sx - t, t, t), (sx, sy - t, sz))]
    hole = (2.0, 3.0, 1.5, 2.5)                   # x0, x1, y0, y1 of the shaft
    x0, x1, y0, y1 = hole
    for lo, hi in (((0, 0), (sx, y0)), ((0, y1), (sx, sy)), ((0, y0), (x0, y1)), ((x1, y0), (sx, y1))):
        parts.append(box((lo[0], lo[1], sz - t), (hi[0], hi[1], sz)))                   # the roof
    stack = (1.6, 3.4, 1.1, 2.9)
    for lo, hi in (((stack[0], stack[2]), (stack[1], y0)), ((stack[0], y1), (stack[1], stack[3])),
                   ((stack[0], y0), (x0, y1)), ((x1, y0), (stack[1], y1))):
        parts.append(box((lo[0], lo[1], sz), (hi[0], hi[1], sz + 1.0)))                 # the chimney
    v, tri = merge_boxes(parts)
    grid = core.voxelize(v, tri, resolution=96)
    res = core.analyze(grid, border="empty")
    lp = core.light_portals(res, mesh=(v, tri))
    vs = grid.voxel_size
    assert len(lp.exterior) == 1
    r = lp.exterior[0]
    assert r.axis == 2 and r.normal[2] == -1.0
    lo, hi = _bounds(r)
    assert np.allclose([lo[0], hi[0], lo[1], hi[1]], hole, atol=EXACT * vs)
    assert abs(r.centre[2] - (sz + 1.0)) <= EXACT * vs                 # the mouth's plane, the stack's top


def test_interior_doors_stay_within_a_voxel_and_the_mesh_is_checked():
    sample = sd.daylit()
    grid = core.voxelize(sample.vertices, sample.triangles, resolution=96)
    res = core.analyze(grid, border="empty")
    lp = core.light_portals(res, mesh=core.RayScene(sample.vertices, sample.triangles))
    vs = grid.voxel_size
    assert len(lp.interior) == len(sd.INTERIOR["daylit"])
    for name in sd.INTERIOR["daylit"]:
        c, n, u, v = sd.passage_rectangle(sample, name)
        axis = int(np.flatnonzero(n)[0])
        lat = [b for b in range(3) if b != axis]
        half = (np.abs(u) + np.abs(v))[lat]
        assert any(r.axis == axis and np.all(np.abs(r.centre - c)[lat] + (np.abs(r.u) + np.abs(r.v))[lat]
                                              <= half + vs) for r in lp.interior)
    with pytest.raises(ValueError, match="triangles"):
        core.light_portals(res, mesh="walls.obj")
