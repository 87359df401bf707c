"""A sample house: two storeys, six rooms, doors open at different angles, windows, a staircase.

Built like the scenes of :mod:`core.scenes.samples` (closed, non-overlapping boxes; world metres, Z up)
and with its helpers, so the same parts can be written to a .blend. Every named space is in
``areas`` and every narrow opening in ``passages``, so ``bench/regions.py`` can score a labeling
against the rooms a person would name.

Plan (x east, y north), the same on both floors: a south row of two rooms split at
``x = split`` (living room and kitchen below, two bedrooms above) and a north strip (the hall
below, the landing above) behind an interior wall at ``y = row_depth``. A straight stair runs
east along the north wall of the hall up through a well in the middle floor.

- doors (0.9 m wide, 2.0 m high) from each south room into the north strip, their leaves open
  into the room by ``door_angles`` degrees (living, kitchen, bedroom 1, bedroom 2); the narrowest gap is
  ``0.9 * sin(min angle)``;
- a wide archway between the living room and the kitchen (a passage a person still sees as a
  boundary between two rooms);
- the staircase is open to the hall and to the landing, as a person sees it: its air belongs
  to the hall below the middle floor and to the landing above it; the well is a passage;
- windows: openings in the outer walls closed by a glass pane on the outside face, so each is
  a recess (embrasure) of the room's space, not a way out.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from .parts import Proportions, arr, box, part, rotated_box, wall_x, wall_y
from .samples import SampleScene

DOOR_W, DOOR_H = 0.9, 2.0


def _stairs(x0, y0, z0, run, width, rise, steps):
    """Solid steps rising east from (x0, y0, z0): step i is a block up to its tread."""
    return [box((x0 + i * run, y0, z0), (x0 + (i + 1) * run, y0 + width, z0 + (i + 1) * rise))
            for i in range(steps)]


def _door(x0, y_wall, z0, angle_deg, thickness=0.05):
    """A door leaf hinged on the room side (y < y_wall) of a wall at x0, opened ``angle_deg``
    into the room (-y)."""
    return rotated_box((x0, y_wall - thickness, z0), (DOOR_W - 0.02, thickness, DOOR_H - 0.02),
                        -math.radians(angle_deg))


def _windows(size, t, floors, pane=0.02):
    """Window holes per outer wall and the glass panes closing them on the outside face."""
    sx, sy, _ = size
    holes = {"south": [], "north": [], "west": [], "east": []}
    for z in floors:
        za, zb = z + 0.9, z + 2.1
        holes["south"] += [(1.4, 2.6, za, zb), (3.8, 5.0, za, zb), (7.3, 8.5, za, zb)]
        holes["west"] += [(1.8, 3.0, za, zb)]
        holes["east"] += [(1.8, 3.0, za, zb)]
    holes["north"] += [(1.2, 2.4, floors[1] + 0.9, floors[1] + 2.1)]
    panes = [box((a, 0, za), (b, pane, zb)) for a, b, za, zb in holes["south"]]
    panes += [box((a, sy - pane, za), (b, sy, zb)) for a, b, za, zb in holes["north"]]
    panes += [box((0, a, za), (pane, b, zb)) for a, b, za, zb in holes["west"]]
    panes += [box((sx - pane, a, za), (sx, b, zb)) for a, b, za, zb in holes["east"]]
    return holes, panes


def _shell(size, t, slabs, holes):
    """Outer walls with window holes between the floor slabs, and the slabs (with the well)."""
    sx, sy, sz = size
    out = []
    for (_, z1), (za, _) in zip(slabs[:-1], slabs[1:]):
        lo, hi = z1, za  # one storey between a slab's top and the next slab's bottom
        sel = [h for h in holes["south"] if lo < h[2] < hi]
        out += wall_x(0, sx, 0, t, lo, hi, [(a, b, c, d) for a, b, c, d in sel])
        sel = [h for h in holes["north"] if lo < h[2] < hi]
        out += wall_x(0, sx, sy - t, sy, lo, hi, sel)
        sel = [h for h in holes["west"] if lo < h[2] < hi]
        out += wall_y(0, t, t, sy - t, lo, hi, sel)
        sel = [h for h in holes["east"] if lo < h[2] < hi]
        out += wall_y(sx - t, sx, t, sy - t, lo, hi, sel)
    return out


def narrowest(scene) -> float:
    """The narrowest named passage of a house, metres: the gap beside the least open door leaf."""
    return DOOR_W * math.sin(math.radians(min(scene.params["door_angles"])))


def _south_rooms(boxes, size, floors, walls, door_x, door_angles, arch):
    """The inner walls, doors and arch of the two south rooms of each storey, added to
    ``boxes``; returns their areas."""
    (sx, t, storey), (f0, f1), (yw0, yw1, xs0, xs1) = size, floors, walls
    rooms = {}
    for z0, names, angles in ((f0, ("living", "kitchen"), door_angles[:2]),
                              (f1, ("bedroom_1", "bedroom_2"), door_angles[2:])):
        z1 = z0 + storey
        boxes += wall_x(t, sx - t, yw0, yw1, z0, z1, [(x, x + DOOR_W, z0, z0 + DOOR_H) for x in door_x])
        wall_holes = [(arch[0], arch[1], z0, z0 + arch[2])] if z0 == f0 else []
        boxes += wall_y(xs0, xs1, t, yw0, z0, z1, wall_holes)
        rooms[names[0]] = (arr(t, t, z0), arr(xs0, yw0, z1))
        rooms[names[1]] = (arr(xs1, t, z0), arr(sx - t, yw0, z1))
        boxes += [_door(x, yw0, z0, a) for x, a in zip(door_x, angles)]
    return rooms


@dataclass(frozen=True)
class House(Proportions):
    """The two-storey house's proportions (metres, degrees): the keywords of :func:`house`."""

    width: float = 10.0
    depth: float = 8.0
    storey: float = 2.6
    slab: float = 0.2
    wall: float = 0.3
    inner: float = 0.15
    row_depth: float = 5.0
    split: float = 6.0
    door_angles: tuple = (90.0, 35.0, 60.0, 20.0)
    door_x: tuple = (2.0, 7.0)
    arch: tuple = (2.0, 3.2, 2.2)
    stair_x: float = 5.0
    stair_width: float = 1.0
    steps: int = 14


def house(**params) -> SampleScene:
    """A two-storey house of six rooms and a staircase (see the module notes).

    Parameters
    ----------
    width, depth : outer size in x and y, metres.
    storey, slab, wall, inner : clear height of a storey, floor thickness, outer and inner
        wall thickness, metres.
    row_depth, split : y of the wall between the south rooms and the hall / landing, and x of
        the wall between the two south rooms.
    door_angles : opening angles, degrees, of the doors of the living room, the kitchen,
        bedroom 1 and bedroom 2 (the smallest sets the narrowest gap, :func:`narrowest`).
    door_x : x of the hinge side of the west and east doors.
    arch : (y0, y1, height) of the archway between the living room and the kitchen.
    stair_x, stair_width, steps : start of the stair (it rises east, 0.25 m a step), its
        width, and the number of steps from floor to floor.

    Returns
    -------
    SampleScene named ``"house"`` with ``areas`` for the six rooms (living, kitchen, hall,
    bedroom_1, bedroom_2, landing) and ``passages`` for the four doors, the arch and the stair
    well.

    Examples
    --------
    >>> h = house()
    >>> sorted(h.areas), round(narrowest(h), 2)
    (['bedroom_1', 'bedroom_2', 'hall', 'kitchen', 'landing', 'living'], 0.31)
    """
    p = House(**params)  # unknown names are refused here
    t, sx, sy = p.wall, p.width, p.depth
    f0, f1 = p.slab, 2 * p.slab + p.storey                  # floor levels of the two storeys
    sz = 3 * p.slab + 2 * p.storey
    rise = (f1 - f0) / p.steps
    run = 0.25
    st_y0, st_y1, st_x1 = sy - t - p.stair_width, sy - t, p.stair_x + p.steps * run
    slabs = [(0, p.slab), (f0 + p.storey, f1), (sz - p.slab, sz)]
    holes, panes = _windows((sx, sy, sz), t, (f0, f1))
    boxes = _shell((sx, sy, sz), t, slabs, holes)
    boxes.append(box((0, 0, 0), (sx, sy, p.slab)))
    boxes.append(box((0, 0, sz - p.slab), (sx, sy, sz)))
    mid = slabs[1]  # the middle floor, around the stair well
    boxes += [box((0, 0, mid[0]), (sx, st_y0, mid[1])),
              box((0, st_y0, mid[0]), (p.stair_x, sy, mid[1])),
              box((st_x1, st_y0, mid[0]), (sx, sy, mid[1])),
              box((p.stair_x, st_y1, mid[0]), (st_x1, sy, mid[1]))]
    yw0, yw1 = p.row_depth - p.inner / 2, p.row_depth + p.inner / 2
    xs0, xs1 = p.split - p.inner / 2, p.split + p.inner / 2
    rooms = _south_rooms(boxes, (sx, t, p.storey), (f0, f1), (yw0, yw1, xs0, xs1), p.door_x, p.door_angles, p.arch)
    boxes += _stairs(p.stair_x, st_y0, f0, run, p.stair_width, rise, p.steps)
    parts = (part("walls", boxes[:-p.steps]), part("stairs", boxes[-p.steps:]), part("windows", panes))
    rooms["hall"] = (arr(t, yw1, f0), arr(sx - t, sy - t, f0 + p.storey))
    rooms["landing"] = (arr(t, yw1, f1), arr(sx - t, sy - t, f1 + p.storey))
    passages = {f"door_{k}": (arr(x, yw0 - DOOR_W * math.sin(math.radians(a)) - 0.05, z),
                              arr(x + DOOR_W, yw1, z + DOOR_H))
                for k, x, z, a in zip(("living", "kitchen", "bedroom_1", "bedroom_2"),
                                      p.door_x * 2, (f0, f0, f1, f1), p.door_angles)}
    passages["arch"] = (arr(xs0, p.arch[0], f0), arr(xs1, p.arch[1], f0 + p.arch[2]))
    passages["stair_well"] = (arr(p.stair_x, st_y0, mid[0]), arr(st_x1, st_y1, mid[1]))
    points = {k: (lo + hi) / 2 for k, (lo, hi) in rooms.items()}
    points["stairs"] = arr(p.stair_x + 0.5, (st_y0 + st_y1) / 2, f0 + 1.5)
    light = arr(sx * 0.3, p.row_depth * 0.5, f1 + p.storey - 0.4)
    scene = SampleScene(name="house", parts=parts, light=light,
                        camera=arr(t + 0.8, yw1 + 1.0, f0 + 1.6),
                        camera_target=arr(p.stair_x, (st_y0 + st_y1) / 2, f1),
                        points=points, passages=passages, params=asdict(p), areas=rooms)
    return replace(scene, narrowest_passage=narrowest(scene))
