"""Sample scenes lit only by the world (sky), for Cycles light portals.

- :func:`daylit` - a main room with three windows of different sizes and an open door to the
  outside, and a back room behind a door ajar (no window of its own).
- :func:`ajar_door_to_sky` - the paper's Ajar Door (:func:`core.scenes.samples.ajar_door`) with a
  window in the back room's far wall, so the world reaches it (the light of the paper's
  scene becomes the sky seen through that window).

Both return a :class:`core.scenes.samples.SampleScene` whose ``passages`` are the exact openings as
the generator made them: a rectangle on the inner face of the wall, given as a ``(lo, hi)``
box of zero thickness along the wall's normal. :func:`passage_rectangle` turns one into a
centre, an inward unit normal and two half-extent vectors. :data:`EXTERIOR` and
:data:`INTERIOR` say which passages open to the world and which join two rooms.
World units are metres, Z is up.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .parts import Proportions, arr, box, box_shell, part, rotated_box, table, wall_x, wall_y
from .samples import SampleScene, ajar_door

DAYLIT_NAMES = ("daylit", "ajar_door_to_sky")

# Passage names by kind, per scene.
EXTERIOR = {"daylit": ("window_large", "window_small", "window_west", "front_door"),
            "ajar_door_to_sky": ("window",)}
INTERIOR = {"daylit": ("inner_door",), "ajar_door_to_sky": ("doorway",)}


def _rect_x(xa, xb, y, za, zb):
    """A rectangle in the plane y = const (a wall with its normal along y)."""
    return arr(xa, y, za), arr(xb, y, zb)


def _rect_y(x, ya, yb, za, zb):
    return arr(x, ya, za), arr(x, yb, zb)


@dataclass(frozen=True)
class Daylit(Proportions):
    """The daylit house's proportions (metres, degrees): the keywords of :func:`daylit`."""

    main_length: float = 6.0
    depth: float = 6.0
    back_length: float = 3.0
    height: float = 3.0
    wall: float = 0.2
    large: tuple = (1.0, 2.6, 1.0, 2.2)
    small: tuple = (3.8, 4.6, 1.4, 2.0)
    west: tuple = (2.2, 3.2, 0.8, 2.2)
    front_door: tuple = (2.0, 3.0, 2.1)
    inner_door: tuple = (1.0, 2.0, 2.0)
    door_angle_deg: float = 20.0
    door_thickness: float = 0.05
    east: tuple | None = None


def daylit(**params) -> SampleScene:
    """A main room lit by the sky through three windows and an open door; a back room behind a door ajar.

    Parameters
    ----------
    main_length, back_length : inner x extents (m) of the main room and of the back room,
        which lies east of it, behind a dividing wall.
    depth, height, wall : inner y extent, outer height and wall thickness (m).
    large, small : (x0, x1, z0, z1) of the two windows in the south wall (y = 0).
    west : (y0, y1, z0, z1) of the window in the west wall (x = 0).
    front_door : (x0, x1, door height) of the doorway in the north wall, to the outside; its
        leaf stands open at 90 degrees inside the room, against nothing.
    inner_door : (y0, y1, door height) of the doorway in the dividing wall; its leaf hinges
        on the back-room face and is open by ``door_angle_deg`` into the back room.
    east : None (the back room has no window), or (y0, y1, z0, z1) of a window in the back
        room's east wall (``passages["window_east"]``).

    Returns
    -------
    SampleScene, with ``passages`` the five openings on the inner faces of their walls
    (the inner door's on the main-room face) and ``areas`` the two rooms.
    """
    p = Daylit(**params)  # unknown names are refused here
    t = p.wall
    x_div = t + p.main_length                      # dividing wall spans x in [x_div, x_div + t]
    sx = x_div + t + p.back_length + t
    sy = t + p.depth + t
    top = p.height - t
    boxes = [box((0, 0, 0), (sx, sy, t)), box((0, 0, top), (sx, sy, p.height)),   # floor, ceiling
             box((sx - t, t, t), (sx, sy - t, top))]                            # east wall
    if p.east:
        boxes[2:] = wall_y(sx - t, sx, t, sy - t, t, top, holes=[p.east])
    boxes += wall_x(0, sx, 0, t, t, top, holes=[p.large, p.small])                 # south
    fx0, fx1, fh = p.front_door
    boxes += wall_x(0, sx, sy - t, sy, t, top, holes=[(fx0, fx1, t, t + fh)])  # north
    boxes += wall_y(0, t, t, sy - t, t, top, holes=[p.west])                     # west
    iy0, iy1, ih = p.inner_door
    boxes += wall_y(x_div, x_div + t, t, sy - t, t, top, holes=[(iy0, iy1, t, t + ih)])
    parts = [part("walls", boxes)]
    # Front door leaf: hinged at the doorway's east jamb, open 90 degrees into the room.
    parts.append(part("front_door", [box((fx1, sy - t - (fx1 - fx0) + 0.02, t),
                                          (fx1 + p.door_thickness, sy - t, t + fh - 0.02))]))
    # Inner door leaf: along +y on the back-room face, swung into the back room (+x).
    angle = math.radians(p.door_angle_deg)
    leaf = rotated_box((x_div + t, iy0, t), (p.door_thickness, iy1 - iy0 - 0.02, ih - 0.02), -angle)
    parts.append(part("inner_door", [leaf]))
    parts.append(part("table", table((2.2, 2.6), (1.6, 0.9, 0.75), floor=t)))
    passages = {
        "window_large": _rect_x(p.large[0], p.large[1], t, p.large[2], p.large[3]),
        "window_small": _rect_x(p.small[0], p.small[1], t, p.small[2], p.small[3]),
        "window_west": _rect_y(t, p.west[0], p.west[1], p.west[2], p.west[3]),
        "front_door": _rect_x(fx0, fx1, sy - t, t, t + fh),
        "inner_door": _rect_y(x_div, iy0, iy1, t, t + ih),
    }
    if p.east:
        passages["window_east"] = _rect_y(sx - t, *p.east)
    main = (arr(t, t, t), arr(x_div, sy - t, top))
    back = (arr(x_div + t, t, t), arr(sx - t, sy - t, top))
    return SampleScene(
        name="daylit", parts=tuple(parts),
        light=arr(t + p.main_length / 2, sy / 2, top - 0.4),      # no lamp is made; the sky lights it
        camera=arr(x_div - 0.5, sy - t - 0.6, 1.6),
        camera_target=arr(t + 1.5, t + 1.0, 1.2),
        points={"main_room": arr(t + p.main_length / 2, sy / 2, 1.4),
                "back_room": arr(x_div + t + p.back_length / 2, sy / 2 + 1.0, 1.4),
                "outside": arr(t + 1.8, -1.0, 1.6)},
        passages=passages, params=asdict(p),
        areas={"main_room": main, "back_room": back}, world="sky",
        narrowest_passage=(p.inner_door[1] - p.inner_door[0]) * math.sin(math.radians(p.door_angle_deg)))


def ajar_door_to_sky(*, window=(4.0, 5.4, 1.0, 2.2), **params) -> SampleScene:
    """The Ajar Door with a window ``(x0, x1, z0, z1)`` in the back room's far (north) wall.

    Every other part, point and area is :func:`core.scenes.samples.ajar_door`'s (same ``params``);
    the walls are rebuilt with the same helpers so the window is a clean hole.
    """
    base = ajar_door(**params)
    p = base.params
    t, sx, height = p["wall"], p["room_width"], p["height"]
    sy = t + p["main_depth"] + t + p["back_depth"] + t
    y_div = t + p["main_depth"]
    shell = box_shell((sx, sy, height), t)
    shell[3:4] = wall_x(0, sx, sy - t, sy, t, height - t, holes=[window])    # north wall
    div = wall_x(t, sx - t, y_div, y_div + t, t, height - t,
                  holes=[(p["door_x"], p["door_x"] + p["door_width"], t, t + p["door_height"])])
    parts = (part("walls", shell + div),) + tuple(base.parts[1:])
    x0, x1, z0, z1 = window
    dx, dw, dh = p["door_x"], p["door_width"], p["door_height"]
    passages = {"window": _rect_x(x0, x1, sy - t, z0, z1),
                "doorway": _rect_x(dx, dx + dw, y_div, t, t + dh)}
    return SampleScene(name="ajar_door_to_sky", parts=parts, light=base.light, camera=base.camera,
                       camera_target=base.camera_target, points=dict(base.points),
                       passages=passages, params={**p, "window": tuple(window)},
                       areas=dict(base.areas), world="sky", narrowest_passage=base.narrowest_passage)


def passage_rectangle(scene: SampleScene, name: str):
    """Centre, unit normal into the room, and half-extent vectors (u, v) of a passage.

    The normal is the axis along which the passage box has zero thickness, pointing into
    the room (one of ``scene.areas``) whose box lies just beyond the rectangle on that side;
    ``u`` and ``v`` follow the other two axes in increasing order.
    """
    lo, hi = (np.asarray(a, float) for a in scene.passages[name])
    flat = np.flatnonzero(np.isclose(hi - lo, 0.0))
    if len(flat) != 1:
        raise ValueError(f"passage {name!r} of scene {scene.name!r} is not a flat rectangle")
    axis = int(flat[0])
    centre = (lo + hi) / 2
    normal = np.zeros(3)
    for sign in (1.0, -1.0):
        probe = centre.copy()
        probe[axis] += sign * 1e-3
        if any(np.all(probe >= a) and np.all(probe <= b) for a, b in scene.areas.values()):
            normal[axis] = sign
            break
    if not normal.any():
        raise ValueError(f"passage {name!r} of scene {scene.name!r} touches no room")
    half = np.diag((hi - lo) / 2)
    u, v = (half[a] for a in range(3) if a != axis)
    return centre, normal, u, v


def daylit_scene(name: str, **params) -> SampleScene:
    """Build one of :data:`DAYLIT_NAMES` by name."""
    builders = {"daylit": daylit, "ajar_door_to_sky": ajar_door_to_sky}
    if name not in builders:
        raise ValueError(f"unknown daylit sample scene {name!r}; choose one of {DAYLIT_NAMES}")
    return builders[name](**params)
