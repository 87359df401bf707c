"""Light portals on openings in walls at any angle (core/lights/pipeline.py, core/scenes/interiors.py).

A generated family of interiors: one wall turned 0-60 degrees about z (a bay), a polygonal apse,
a roof pitched 30 degrees with a roof window, mullions and a glass pane in a turned window, a
skylight at the top of a shaft, two and three storeys joined by a stairwell (an opening inside
the house, which gets no portal), a row of six small windows facing a large one. At the default resolution every opening to the sky gets exactly
one portal in its own plane (centre within 0.1 m, each side within 10 %), facing into the room,
and there is no other portal.
"""

import numpy as np
import pytest

import core
from core.lights import frame
from core.scenes import interiors as si

SCENES = {f"bay_{a}": (lambda a=a: si.bay_room(float(a))) for a in (0, 10, 20, 45, 60)}
SCENES["bay_30_mullions_glass_skylight"] = lambda: si.bay_room(30.0, mullions=True, glass=True, skylight=True)
SCENES["apse"] = si.apse_room
SCENES["pitched_30"] = si.pitched_room
SCENES["storeys_2"] = si.storeys_room
SCENES["storeys_3_bay_45"] = lambda: si.storeys_room(3, 45.0)
SCENES["row_6_large"] = lambda: si.row_room(6, large=(2.4, 1.6))


def _sides(r, u, v):
    """The portal's full extents along the opening's unit sides u, v."""
    return [2 * (abs(r.u @ d) + abs(r.v @ d)) for d in (u, v)]


@pytest.mark.parametrize("name", list(SCENES))
def test_every_opening_gets_one_portal_in_its_own_plane(name):
    scene = SCENES[name]()
    lp = core.extract_light_portals(*scene.solid)
    assert len(lp.exterior) == len(scene.openings), [(r.centre.round(2), r.normal.round(2)) for r in lp.exterior]
    unused = list(lp.exterior)
    for key, (c, n, u, v) in scene.openings.items():
        r = unused.pop(int(np.argmin([np.linalg.norm(r.centre - c) for r in unused])))
        d = r.centre - c
        assert np.linalg.norm(d - (d @ n) * n) <= 0.1 and abs(d @ n) <= 0.1, (key, d)
        size = np.array([2 * np.linalg.norm(u), 2 * np.linalg.norm(v)])
        got = np.array(_sides(r, u / np.linalg.norm(u), v / np.linalg.norm(v)))
        assert np.all(np.abs(got / size - 1) <= 0.10), (key, got, size)
        assert np.degrees(np.arccos(min(1.0, float(r.normal @ n)))) < 2.0, (key, r.normal, n)  # into the room




def test_the_local_frame_of_a_turned_window_is_its_wall():
    scene = si.bay_room(20.0)
    v, t = scene.solid
    c, n, _, _ = scene.openings["bay"]
    corners = v[t]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    rot = frame.local_frame(core.RayScene(v, t), normals, c - 0.1 * n, 1.0)
    assert rot is not None and not frame.is_square(rot)
    assert max(abs(rot @ n)) > np.cos(np.radians(0.5))       # the wall's normal is one of its axes
    c0, n0, _, _ = scene.openings["south"]
    assert frame.is_square(frame.local_frame(core.RayScene(v, t), normals, c0 - 0.1 * n0, 1.0))



def test_no_portal_where_the_turned_wall_has_no_window():
    scene = si.bay_room(20.0, bay_window=False)
    lp = core.extract_light_portals(*scene.solid)
    assert list(scene.openings) == ["south"] and len(lp.exterior) == 1
    assert np.linalg.norm(lp.exterior[0].centre - scene.openings["south"][0]) < 0.01
