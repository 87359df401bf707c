"""Light portals of a building turned about z (core/lights/frame.py, core/lights/pipeline.py).

The oracle: the generator's exact rectangles, turned with the mesh. Measured square to the
world's axes, a turned building's openings are not found (the test below shows it); measured in
the building's own frame (``wall_frame``) they must be the turned rectangles, to float precision.
"""

import doctest

import numpy as np
import pytest

import core
import core.lights.pipeline
from bench import light_portals_room as room
from core.lights import turn, wall_frame
from core.scenes import daylit as sd
from core.scenes.parts import box, merge_boxes

EXACT = 0.02  # voxels


def _samples():
    return [(sd.daylit(), sd.EXTERIOR["daylit"]), (sd.ajar_door_to_sky(), sd.EXTERIOR["ajar_door_to_sky"]),
            (room.one_window_room(), room.EXTERIOR)]


def _square(deg):
    """``deg`` brought into (-45, 45]: the turn that squares walls turned by ``deg``."""
    return (deg + 45.0) % 90.0 - 45.0 if (deg + 45.0) % 90.0 else 45.0


@pytest.mark.parametrize("deg", [0.0, 0.5, 3.0, 17.0, 30.0, -33.0, 44.0, 90.0, 123.0])
def test_wall_frame_finds_the_turn(deg):
    for sample, _ in _samples():
        v = sample.vertices @ turn(np.radians(deg)).T
        got = np.degrees(wall_frame(v, sample.triangles))
        want = _square(deg)
        assert abs(got - want) < 1e-7 or abs(abs(got - want) - 90) < 1e-7, (sample.name, deg, got)


def test_wall_frame_is_zero_without_walls_or_without_one_direction():
    floor = box((0, 0, 0), (4, 4, 0.1))
    # a floor's two big faces are horizontal; its thin sides are walls, square: 0 either way
    assert wall_frame(*floor) == 0.0
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    assert wall_frame(tri, [[0, 1, 2]]) == 0.0                  # no wall at all
    # a round tower of 36 equal sides: its walls face every way, no frame
    a = np.radians(np.arange(36) * 10.0)
    ring = np.concatenate([np.stack([np.cos(a), np.sin(a), np.zeros(36)], 1),
                           np.stack([np.cos(a), np.sin(a), np.full(36, 3.0)], 1)])
    quads = [[i, (i + 1) % 36, 36 + (i + 1) % 36, 36 + i] for i in range(36)]
    tris = [[q[0], q[1], q[2]] for q in quads] + [[q[0], q[2], q[3]] for q in quads]
    assert wall_frame(ring, tris) == 0.0
    s = room.one_window_room()   # walls off square by less than 0.01 degree count as square
    assert wall_frame(s.vertices @ turn(np.radians(0.005)).T, s.triangles) == 0.0
    assert wall_frame(s.vertices @ turn(np.radians(0.02)).T, s.triangles) != 0.0


def test_square_axes_miss_a_turned_buildings_openings():
    """Why the frame is needed: the daylit sample turned 15 degrees, measured on world axes."""
    s = sd.daylit()
    v = s.vertices @ turn(np.radians(15.0)).T
    res = core.analyze(core.voxelize(v, s.triangles, resolution=128), border="empty")
    found = core.light_portals(res, mesh=(v, s.triangles)).exterior
    assert len(found) < 4


@pytest.mark.parametrize("deg", [5.0, 30.0, -20.0, 45.0])
@pytest.mark.parametrize("resolution", [96, 144])
def test_turned_openings_are_the_turned_generator_rectangles(deg, resolution):
    r_ = turn(np.radians(deg))
    for sample, names in _samples():
        v = sample.vertices @ r_.T
        lp = core.extract_light_portals(v, sample.triangles, core.Settings(resolution=resolution))
        vs = float(np.ptp(v @ turn(wall_frame(v, sample.triangles)), axis=0).max()) / resolution
        assert len(lp.exterior) == len(names), (sample.name, deg, resolution)
        assert lp.frame == pytest.approx(np.radians(_square(deg)))
        for name in names:
            c, n, u, w = (r_ @ x for x in sd.passage_rectangle(sample, name))
            r = min((r for r in lp.exterior if r.normal @ n > 1 - 1e-9), key=lambda r: np.linalg.norm(r.centre - c))
            assert np.linalg.norm(r.centre - c) <= EXACT * vs, (sample.name, name, r.centre, c)
            assert sorted([np.linalg.norm(r.u), np.linalg.norm(r.v)]) == pytest.approx(
                sorted([np.linalg.norm(u), np.linalg.norm(w)]), abs=EXACT * vs)
            assert abs(r.u @ r.normal) < 1e-9 and abs(r.v @ r.normal) < 1e-9 and abs(r.u @ r.v) < 1e-9
            assert np.cross(r.u, r.v) @ r.normal > 0
        # no spurious door between rooms (the door ajar itself is missed at some ties: daylit at
        # 144 voxels turned -20 degrees, as square at other positions; bench/light_portals_fit.py)
        assert len(lp.interior) <= len(sd.INTERIOR.get(sample.name, ()))


def test_square_scenes_take_the_world_axes_and_settings_follow_the_turn():
    s = room.one_window_room()
    st = core.Settings(resolution=96)
    square = core.extract_light_portals(s.vertices, s.triangles, st)
    direct = core.light_portals(core.extract(s.vertices, s.triangles, st.replace(border="empty")).analysis,
                                mesh=(s.vertices, s.triangles))
    assert [r.centre.tolist() for r in square.exterior] == [r.centre.tolist() for r in direct.exterior]
    assert square.frame == 0.0
    # turned 25 degrees with bounds and a seed in the room: both turned with the mesh
    r_ = turn(np.radians(25.0))
    v = s.vertices @ r_.T
    lo, hi = v.min(0) - 0.3, v.max(0) + 0.3
    seed = r_ @ np.array([3.0, 2.2, 1.5])
    lp = core.extract_light_portals(v, s.triangles, st.replace(bounds=(tuple(lo), tuple(hi)), seeds=(tuple(seed),)))
    c, n, _, _ = (r_ @ x for x in sd.passage_rectangle(s, "window"))
    assert len(lp.exterior) == 1 and np.linalg.norm(lp.exterior[0].centre - c) < 1e-3


def test_extract_light_portals_doctest_runs():
    assert doctest.testmod(core.lights.pipeline).failed == 0


def test_a_closed_turned_box_has_no_opening():
    parts = [box((0, 0, 0), (4, 3, 0.2)), box((0, 0, 2.8), (4, 3, 3.0)), box((0, 0, 0.2), (4, 0.2, 2.8)),
             box((0, 2.8, 0.2), (4, 3, 2.8)), box((0, 0.2, 0.2), (0.2, 2.8, 2.8)), box((3.8, 0.2, 0.2), (4, 2.8, 2.8))]
    v, t = merge_boxes(parts)
    v = v @ turn(np.radians(20.0)).T
    lp = core.extract_light_portals(v, t, core.Settings(resolution=64))
    assert lp.exterior == () and lp.interior == ()
