"""The project's sample scenes as plain arrays (no Blender): Ajar door, Corridor, Church.

Each scene is built from parameters out of closed, axis-aligned (or, for the door, rotated)
boxes that do not overlap, so every part is watertight and any voxelizer sees solid walls.
World units are metres, Z is up. ``tools/make_sample_blends.py`` turns the same parts into
the committed ``sample_blends/*.blend`` files, and the core tests use these arrays directly.

- :func:`ajar_door` - two rooms joined by a slightly open door, a table in the main room
  (the paper's Fig. 1; at ``voxel_size=0.1`` its bounds give the paper's 72 x 118 x 28 grid).
- :func:`corridor` - a long, low corridor whose narrow exits open into a large hall (the
  paper's Sponza corridor case, Fig. 9).
- :func:`church` - a tall nave, two low side aisles behind rows of columns and a chapel at
  the end of the south aisle (the paper's Sibenik case, Figs. 7-8).

Where the light, the camera and the narrow passages are is in ``docs/samples.md`` and in
each scene's ``points`` / ``passages``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from .parts import Proportions, arr, box, box_shell, part, rotated_box, table, wall_x, wall_y

SAMPLE_NAMES = ("ajar_door", "corridor", "church")

@dataclass(frozen=True)
class SampleScene:
    """A sample scene as plain arrays, world metres, Z up.

    Attributes
    ----------
    name : one of :data:`SAMPLE_NAMES`.
    parts : tuple of :class:`Part` (walls, door, table, ...), each closed.
    light, camera, camera_target : (3,) world points.
    points : dict name -> (3,) world point in empty space: the origins and targets used by the
        claims (for example ``"back_room"``, ``"under_table"``, ``"main_room"``).
    passages : dict name -> (lo, hi) world boxes enclosing each narrow passage.
    areas : dict name -> (lo, hi) world boxes of the rooms (the empty space of each), used to
        say whether a ray "reaches" a room however finely the labeling splits it.
    bounds : (lo, hi) of all geometry.
    params : the keyword arguments the scene was built from (rebuilds it exactly).
    narrowest_passage : float, world width of the narrowest passage that must stay open
        (what :func:`core.suggest_resolution` takes to choose a resolution).
    world : "" for a scene lit by its lamp (``light``), ``"sky"`` for one lit only by the
        world through its openings (:mod:`core.scenes.daylit`; no lamp is made).
    """

    name: str
    parts: tuple = field(repr=False)
    light: np.ndarray = field(repr=False)
    camera: np.ndarray = field(repr=False)
    camera_target: np.ndarray = field(repr=False)
    points: dict = field(repr=False)
    passages: dict = field(repr=False)
    params: dict
    areas: dict = field(default_factory=dict, repr=False)
    narrowest_passage: float = 0.0
    world: str = ""

    @property
    def vertices(self) -> np.ndarray:
        return np.concatenate([p.vertices for p in self.parts])

    @property
    def triangles(self) -> np.ndarray:
        out, base = [], 0
        for p in self.parts:
            out.append(p.triangles + base)
            base += len(p.vertices)
        return np.concatenate(out).astype(np.int32)

    @property
    def bounds(self):
        v = self.vertices
        return v.min(axis=0), v.max(axis=0)


@dataclass(frozen=True)
class AjarDoor(Proportions):
    """The Ajar Door's proportions (metres, degrees): the keywords of :func:`ajar_door`."""

    room_width: float = 7.2
    main_depth: float = 6.8
    back_depth: float = 4.4
    height: float = 2.8
    wall: float = 0.2
    door_x: float = 3.0
    door_width: float = 1.0
    door_height: float = 2.0
    door_angle_deg: float = 20.0
    door_thickness: float = 0.05
    table: bool = True


def ajar_door(**params) -> SampleScene:
    """Two rooms joined by a slightly open door; light in the back room, camera in the main one.

    The door hinges on the back-room face of the dividing wall at ``x = door_x`` and opens by
    ``door_angle_deg`` into the back room, leaving a wedge-shaped gap whose narrowest width is
    about ``door_width * sin(door_angle)`` (0.34 m at 20 degrees) beside the far jamb.
    """
    p = AjarDoor(**params)  # unknown names are refused here
    t = p.wall
    sy = t + p.main_depth + t + p.back_depth + t
    y_div = t + p.main_depth                      # dividing wall spans [y_div, y_div + t]
    shell = box_shell((p.room_width, sy, p.height), t)
    div = wall_x(t, p.room_width - t, y_div, y_div + t, t, p.height - t,
                  holes=[(p.door_x, p.door_x + p.door_width, t, t + p.door_height)])
    parts = [part("walls", shell + div)]
    angle = math.radians(p.door_angle_deg)
    door = rotated_box((p.door_x, y_div + t, t), (p.door_width - 0.02, p.door_thickness, p.door_height - 0.02),
                        angle)
    parts.append(part("door", [door]))
    tx, ty = 2.6, 2.5
    if p.table:
        parts.append(part("table", table((tx, ty), (1.8, 1.0, 0.58), floor=t)))
    gap_lo = arr(p.door_x + p.door_width * math.cos(angle) - 0.1, y_div - 0.05, t)
    gap_hi = arr(p.door_x + p.door_width + 0.05, y_div + t + p.door_width * math.sin(angle), t + p.door_height)
    back_y = y_div + t + p.back_depth / 2
    return SampleScene(
        name="ajar_door", parts=tuple(parts),
        light=arr(p.room_width / 2, back_y + 0.8, p.height - t - 0.3),
        camera=arr(p.room_width / 2, t + 0.8, 1.6),
        camera_target=arr(p.door_x + p.door_width / 2, y_div, 1.2),
        points={
            "back_room": arr(p.door_x + p.door_width + 1.2, back_y, 1.2),
            "back_room_behind_door": arr(p.room_width * 0.3, back_y, 1.4),
            "main_room": arr(p.room_width / 2, t + p.main_depth * 0.7, 1.5),
            "under_table": arr(tx + 0.9, ty + 0.5, t + 0.26),
            "light": arr(p.room_width / 2, back_y + 0.8, p.height - t - 0.3),
        },
        passages={"door_gap": (gap_lo, gap_hi),
                  "doorway": (arr(p.door_x, y_div, t),
                              arr(p.door_x + p.door_width, y_div + t + p.door_width * math.sin(angle)
                                   + p.door_thickness, t + p.door_height)),
                  "under_table": (arr(tx, ty, t), arr(tx + 1.8, ty + 1.0, t + 0.52))},
        areas={"main_room": (arr(t, t, t), arr(p.room_width - t, y_div, p.height - t)),
               "back_room": (arr(t, y_div + t, t), arr(p.room_width - t, sy - t, p.height - t)),
               "under_table": (arr(tx, ty, t), arr(tx + 1.8, ty + 1.0, t + 0.52))},
        params=asdict(p), narrowest_passage=p.door_width * math.sin(angle))


@dataclass(frozen=True)
class Corridor(Proportions):
    """The corridor scene's proportions (metres): the keywords of :func:`corridor`."""

    hall_length: float = 12.0
    hall_depth: float = 7.6
    hall_height: float = 4.6
    corridor_width: float = 1.8
    corridor_height: float = 2.4
    wall: float = 0.2
    divider: float = 0.3
    exit_width: float = 0.6
    exit_height: float = 2.0
    exits: tuple = (3.0, 6.0, 9.0)


def corridor(**params) -> SampleScene:
    """A long, low corridor beside a large hall, joined to it only by narrow exits.

    The corridor runs along x; its ceiling is a solid slab from ``corridor_height`` up to the
    hall's ceiling. ``exits`` are the x centres (measured from the inner west wall) of the
    doorways in the dividing wall.
    """
    p = Corridor(**params)  # unknown names are refused here
    t = p.wall
    sx = t + p.hall_length + t
    y_div = t + p.hall_depth
    y_cor = y_div + p.divider
    sy = y_cor + p.corridor_width + t
    sz = t + p.hall_height + t
    shell = box_shell((sx, sy, sz), t)
    holes = [(t + c - p.exit_width / 2, t + c + p.exit_width / 2, t, t + p.exit_height) for c in p.exits]
    div = wall_x(t, sx - t, y_div, y_cor, t, sz - t, holes)
    slab = [box((t, y_cor, t + p.corridor_height), (sx - t, sy - t, sz - t))]
    parts = (part("walls", shell + div + slab),)
    cy = y_cor + p.corridor_width / 2
    passages = {f"exit_{i + 1}": (arr(h[0], y_div, t), arr(h[1], y_cor, h[3]))
                for i, h in enumerate(holes)}
    return SampleScene(
        name="corridor", parts=parts,
        light=arr(sx / 2, t + p.hall_depth * 0.4, sz - t - 0.6),
        camera=arr(t + 0.6, cy, 1.6),
        camera_target=arr(sx - t, cy, 1.4),
        points={
            "corridor": arr(t + (p.exits[0] + p.exits[1]) / 2, y_cor + p.corridor_width - 0.3, 1.2),
            "corridor_mid": arr(t + p.exits[1] + 1.5, cy, 1.2),
            "hall": arr(sx / 2, t + p.hall_depth / 2, 2.0),
            "light": arr(sx / 2, t + p.hall_depth * 0.4, sz - t - 0.6),
        },
        passages=passages,
        areas={"hall": (arr(t, t, t), arr(sx - t, y_div, sz - t)),
               "corridor": (arr(t, y_cor, t), arr(sx - t, sy - t, t + p.corridor_height))},
        params=asdict(p), narrowest_passage=p.exit_width)


@dataclass(frozen=True)
class Church(Proportions):
    """The church's proportions (metres): the keywords of :func:`church`."""

    length: float = 20.0
    nave_width: float = 5.6
    aisle_width: float = 2.8
    nave_height: float = 8.0
    aisle_height: float = 4.0
    wall: float = 0.2
    column: float = 0.5
    column_spacing: float = 2.0
    chapel_length: float = 2.8
    arch_width: float = 1.0
    arch_height: float = 2.6


def church(**params) -> SampleScene:
    """A tall nave between two low side aisles behind rows of columns, and a chapel.

    The columns stand on the aisle/nave boundary every ``column_spacing`` metres; above the
    aisles a solid block reaches the nave's ceiling (aisle roof and clerestory wall). The chapel
    closes the east end of the south aisle behind a wall with one narrow arch, and a solid wall
    separates it from the nave.
    """
    p = Church(**params)  # unknown names are refused here
    t = p.wall
    c = p.column
    sx = t + p.length + t
    sy = t + p.aisle_width + c + p.nave_width + c + p.aisle_width + t
    sz = t + p.nave_height + t
    ys0, ys1 = t + p.aisle_width, t + p.aisle_width + c            # south column line
    yn0, yn1 = ys1 + p.nave_width, ys1 + p.nave_width + c          # north column line
    za = t + p.aisle_height
    boxes = box_shell((sx, sy, sz), t)
    # aisle roofs + clerestory walls, spanning the column lines
    boxes.append(box((t, t, za), (sx - t, ys1, sz - t)))
    boxes.append(box((t, yn0, za), (sx - t, sy - t, sz - t)))
    x_chapel = sx - t - p.chapel_length                           # chapel occupies [x_chapel, sx - t]
    cols = []
    x = t + p.column_spacing
    while x + c / 2 < x_chapel - t - 0.3:
        cols.append(box((x - c / 2, ys0, t), (x + c / 2, ys1, za)))
        x += p.column_spacing
    x = t + p.column_spacing
    while x + c / 2 < sx - t - 0.3:
        cols.append(box((x - c / 2, yn0, t), (x + c / 2, yn1, za)))
        x += p.column_spacing
    ym = t + p.aisle_width / 2
    chapel = wall_y(x_chapel - t, x_chapel, t, ys0, t, za,
                     holes=[(ym - p.arch_width / 2, ym + p.arch_width / 2, t, t + p.arch_height)])
    chapel.append(box((x_chapel - t, ys0, t), (sx - t, ys1, za)))   # chapel / nave wall
    parts = (part("walls", boxes + chapel), part("columns", cols))
    yc = (ys1 + yn0) / 2
    return SampleScene(
        name="church", parts=parts,
        light=arr((x_chapel + sx - t) / 2, ym, za - 0.6),
        camera=arr(t + 1.0, yc, 1.7),
        camera_target=arr(sx - t, yc, 3.0),
        points={
            "nave": arr(sx / 2, yc, 2.0),
            "south_aisle": arr(sx / 2, ym, 1.5),
            "north_aisle": arr(sx / 2, yn1 + p.aisle_width / 2, 1.5),
            "chapel": arr((x_chapel + sx - t) / 2, ym, 1.5),
            "light": arr((x_chapel + sx - t) / 2, ym, za - 0.6),
        },
        passages={"chapel_arch": (arr(x_chapel - t, ym - p.arch_width / 2, t),
                                  arr(x_chapel, ym + p.arch_width / 2, t + p.arch_height)),
                  "south_columns": (arr(t, ys0, t), arr(x_chapel - t, ys1, za)),
                  "north_columns": (arr(t, yn0, t), arr(sx - t, yn1, za))},
        areas={"nave": (arr(t, ys1, t), arr(sx - t, yn0, sz - t)),
               "south_aisle": (arr(t, t, t), arr(x_chapel - t, ys0, za)),
               "north_aisle": (arr(t, yn1, t), arr(sx - t, sy - t, za)),
               "chapel": (arr(x_chapel, t, t), arr(sx - t, ys0, za))},
        params=asdict(p), narrowest_passage=min(p.arch_width, p.column_spacing - p.column))


_BUILDERS = {"ajar_door": ajar_door, "corridor": corridor, "church": church}


def sample_scene(name: str, **params) -> SampleScene:
    """Build a sample scene by name (one of :data:`SAMPLE_NAMES`), with optional parameters."""
    if name not in _BUILDERS:
        raise ValueError(f"unknown sample scene {name!r}; choose one of {SAMPLE_NAMES}")
    return _BUILDERS[name](**params)
