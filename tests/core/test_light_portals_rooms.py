"""Only the rooms that matter (core/lights/rooms.py): the openings of the camera's room, or of a
collection's, on the daylit house with a window in its back room too."""

import doctest

import numpy as np
import pytest

import core
import core.lights.rooms as rooms
from core.scenes import daylit as sd

EAST = (2.0, 3.4, 1.0, 2.2)      # a window in the back room's east wall


@pytest.fixture(scope="module")
def house():
    s = sd.daylit(east=EAST)
    return s, core.extract_light_portals(s.vertices, s.triangles, core.Settings(resolution=96))


def _is(rect, sample, name, tol=0.05):
    return np.linalg.norm(rect.centre - sd.passage_rectangle(sample, name)[0]) < tol


def test_the_camera_in_the_main_room_skips_the_back_rooms_window(house):
    s, lp = house
    assert len(lp.exterior) == 5
    r = rooms.openings_of_rooms(lp, points=[s.camera])
    assert len(r.seen) == 1 and len(r.kept.exterior) == 4
    assert [_is(x, s, "window_east") for x in r.skipped] == [True]
    for name in sd.EXTERIOR["daylit"]:
        assert sum(_is(x, s, name) for x in r.kept.exterior) == 1, name
    assert r.kept.interior == lp.interior and r.kept.analysis is lp.analysis


def test_in_the_back_room_only_its_window_and_one_door_on_all(house):
    s, lp = house
    r = rooms.openings_of_rooms(lp, points=[s.points["back_room"]])
    assert [_is(x, s, "window_east") for x in r.kept.exterior] == [True] and len(r.skipped) == 4
    wide = rooms.openings_of_rooms(lp, points=[s.points["back_room"]], reach=1)
    assert len(wide.kept.exterior) == 5 and not wide.skipped and len(wide.seen) == 2


def test_a_collections_boxes_pick_their_rooms(house):
    s, lp = house
    table = next(p for p in s.parts if p.name == "table")
    box = (table.vertices.min(0), table.vertices.max(0))
    assert len(rooms.openings_of_rooms(lp, boxes=[box]).kept.exterior) == 4
    both = rooms.openings_of_rooms(lp, boxes=[box], points=[s.points["back_room"]])
    assert len(both.kept.exterior) == 5 and len(both.seen) == 2
    whole = [tuple(a) for a in s.areas["main_room"]], [tuple(a) for a in s.areas["back_room"]]
    assert len(rooms.openings_of_rooms(lp, boxes=whole).kept.exterior) == 5


def test_a_turned_house_keeps_the_same_openings():
    s = sd.daylit(east=EAST)
    turn = core.lights.turn(np.radians(30))
    lp = core.extract_light_portals(s.vertices @ turn.T, s.triangles, core.Settings(resolution=96))
    assert len(lp.exterior) == 5 and lp.frame
    r = rooms.openings_of_rooms(lp, points=[turn @ s.camera])
    assert len(r.kept.exterior) == 4 and len(r.skipped) == 1
    assert np.linalg.norm(r.skipped[0].centre - turn @ sd.passage_rectangle(s, "window_east")[0]) < 0.05


def test_refused_outside_the_rooms_and_without_the_analysis(house):
    s, lp = house
    with pytest.raises(ValueError, match="inside a room"):
        rooms.openings_of_rooms(lp, points=[s.points["outside"]])
    with pytest.raises(ValueError, match="reach"):
        rooms.openings_of_rooms(lp, points=[s.camera], reach=-1)
    bare = core.lights.LightPortals(lp.exterior, lp.interior, lp.exterior_labels)
    with pytest.raises(ValueError, match="analysis"):
        rooms.openings_of_rooms(bare, points=[s.camera])


def test_doctests():
    assert doctest.testmod(rooms).failed == 0
