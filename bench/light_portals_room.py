"""The room of issue 9's own measurement, for the light-portal benchmark only (core only, no Blender).

A 6 x 4 x 3 m room (inside) lit only by the world through one 1 x 1 m window: the issue measured
0.064 -> 0.024 RMSE at 32 samples with a portal matching the window. Built with the core's sample
helpers as :mod:`core.scenes.daylit` builds its rooms, and deliberately not one of the samples of
``core.scenes`` (``SAMPLE_NAMES``, ``DAYLIT_NAMES``): other benchmarks and tests would score it.
"""

from __future__ import annotations

from core.scenes.daylit import _rect_x
from core.scenes.parts import arr, box, part, wall_x
from core.scenes.samples import SampleScene

NAME = "one_window_room"
EXTERIOR = ("window",)


def one_window_room(*, length=6.0, depth=4.0, height=3.0, wall=0.2, window=(2.5, 3.5, 1.0, 2.0)) -> SampleScene:
    """One room of ``length x depth x height`` m inside, walls, floor and ceiling ``wall`` thick,
    with one window in the south wall (y = 0).

    Parameters
    ----------
    length, depth, height : inner x, y and z extents (m).
    wall : thickness (m) of the walls, the floor and the ceiling.
    window : (x0, x1, z0, z1), measured from the room's inner south-west corner at floor level:
        the default is 1 x 1 m, centred on the wall, its sill 1 m above the floor.

    Returns
    -------
    SampleScene lit by the world (``world="sky"``), its ``passages`` the window on the wall's
    inner face, a camera in the north-east corner looking at the floor and walls it lights.
    """
    t = wall
    sx, sy, sz = length + 2 * t, depth + 2 * t, height + 2 * t
    x0, x1, z0, z1 = window
    hole = (t + x0, t + x1, t + z0, t + z1)
    boxes = [box((0, 0, 0), (sx, sy, t)), box((0, 0, sz - t), (sx, sy, sz)),        # floor, ceiling
             box((0, sy - t, t), (sx, sy, sz - t)),                                 # north
             box((0, t, t), (t, sy - t, sz - t)), box((sx - t, t, t), (sx, sy - t, sz - t))]  # west, east
    boxes += wall_x(0, sx, 0, t, t, sz - t, holes=[hole])                          # south, the window
    room = (arr(t, t, t), arr(sx - t, sy - t, sz - t))
    params = dict(length=length, depth=depth, height=height, wall=wall, window=tuple(window))
    return SampleScene(
        name=NAME, parts=(part("walls", boxes),), light=arr(sx / 2, sy / 2, sz - t - 0.4),
        camera=arr(sx - t - 0.4, sy - t - 0.4, t + 1.7),
        camera_target=arr(t + (x0 + x1) / 2, t + 1.0, t + 0.3),
        points={"room": arr(sx / 2, sy / 2, t + 1.4), "outside": arr(sx / 2, -1.0, t + 1.5)},
        passages={"window": _rect_x(hole[0], hole[1], t, hole[2], hole[3])}, params=params,
        areas={"room": room}, world="sky", narrowest_passage=min(x1 - x0, z1 - z0))
