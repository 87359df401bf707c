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
from dataclasses import dataclass, field

import numpy as np

SAMPLE_NAMES = ("ajar_door", "corridor", "church")

# Outward-facing triangles of a box whose corners are numbered by bits (x, y, z).
_BOX_TRIS = np.array([
    [0, 2, 3], [0, 3, 1],  # -z
    [4, 5, 7], [4, 7, 6],  # +z
    [0, 1, 5], [0, 5, 4],  # -y
    [2, 6, 7], [2, 7, 3],  # +y
    [0, 4, 6], [0, 6, 2],  # -x
    [1, 3, 7], [1, 7, 5],  # +x
], np.int32)


@dataclass(frozen=True)
class Part:
    """One named mesh of a scene (one Blender object): world vertices (n, 3), triangles (m, 3)."""

    name: str
    vertices: np.ndarray = field(repr=False)
    triangles: np.ndarray = field(repr=False)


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


def box(lo, hi):
    """Vertices (8, 3) and outward triangles (12, 3) of the axis-aligned box [lo, hi]."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if np.any(hi <= lo):
        raise ValueError(f"empty box {lo} - {hi}")
    bits = np.array([[(c >> a) & 1 for a in range(3)] for c in range(8)], float)
    return lo + bits * (hi - lo), _BOX_TRIS.copy()


def _merge(boxes):
    vs, ts, base = [], [], 0
    for v, t in boxes:
        vs.append(v)
        ts.append(t + base)
        base += len(v)
    return np.concatenate(vs), np.concatenate(ts).astype(np.int32)


def _part(name, boxes):
    v, t = _merge(boxes)
    return Part(name, v, t)


def _wall_x(x0, x1, y0, y1, z0, z1, holes=()):
    """A wall spanning x in [x0, x1] (normal along y), with rectangular holes (xa, xb, za, zb)."""
    out, x = [], x0
    for xa, xb, za, zb in sorted(holes):
        if xa > x:
            out.append(box((x, y0, z0), (xa, y1, z1)))
        if za > z0:
            out.append(box((xa, y0, z0), (xb, y1, za)))
        if zb < z1:
            out.append(box((xa, y0, zb), (xb, y1, z1)))
        x = xb
    if x < x1:
        out.append(box((x, y0, z0), (x1, y1, z1)))
    return out


def _wall_y(x0, x1, y0, y1, z0, z1, holes=()):
    """A wall spanning y in [y0, y1] (normal along x), with holes (ya, yb, za, zb)."""
    out = _wall_x(y0, y1, x0, x1, z0, z1, holes)
    swapped = []
    for v, t in out:
        v = v[:, [1, 0, 2]]
        swapped.append((v, t[:, [0, 2, 1]]))  # swapping two axes flips orientation
    return swapped


def _shell(size, t):
    """Floor, ceiling and four outer walls of a box-shaped building, not overlapping."""
    sx, sy, sz = size
    return [
        box((0, 0, 0), (sx, sy, t)),
        box((0, 0, sz - t), (sx, sy, sz)),
        box((0, 0, t), (sx, t, sz - t)),
        box((0, sy - t, t), (sx, sy, sz - t)),
        box((0, t, t), (t, sy - t, sz - t)),
        box((sx - t, t, t), (sx, sy - t, sz - t)),
    ]


def _rotated_box(hinge, size, angle):
    """A box of ``size`` with its -x, -y, -z corner at ``hinge``, rotated by ``angle`` about z."""
    v, t = box((0, 0, 0), size)
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    return v @ rot.T + np.asarray(hinge, float), t


def _table(x0, y0, length, width, height, top=0.06, leg=0.08, floor=0.0):
    x1, y1 = x0 + length, y0 + width
    z_top = floor + height
    legs = [box((x, y, floor), (x + leg, y + leg, z_top - top))
            for x in (x0, x1 - leg) for y in (y0, y1 - leg)]
    return legs + [box((x0, y0, z_top - top), (x1, y1, z_top))]


def _arr(*xyz):
    return np.array(xyz, float)


def ajar_door(*, room_width=7.2, main_depth=6.8, back_depth=4.4, height=2.8, wall=0.2,
              door_x=3.0, door_width=1.0, door_height=2.0, door_angle_deg=20.0,
              door_thickness=0.05, table=True) -> SampleScene:
    """Two rooms joined by a slightly open door; light in the back room, camera in the main one.

    The door hinges on the back-room face of the dividing wall at ``x = door_x`` and opens by
    ``door_angle_deg`` into the back room, leaving a wedge-shaped gap whose narrowest width is
    about ``door_width * sin(door_angle)`` (0.34 m at 20 degrees) beside the far jamb.
    """
    params = dict(room_width=room_width, main_depth=main_depth, back_depth=back_depth,
                  height=height, wall=wall, door_x=door_x, door_width=door_width,
                  door_height=door_height, door_angle_deg=door_angle_deg,
                  door_thickness=door_thickness, table=table)
    t = wall
    sy = t + main_depth + t + back_depth + t
    y_div = t + main_depth                      # dividing wall spans [y_div, y_div + t]
    shell = _shell((room_width, sy, height), t)
    div = _wall_x(t, room_width - t, y_div, y_div + t, t, height - t,
                  holes=[(door_x, door_x + door_width, t, t + door_height)])
    parts = [_part("walls", shell + div)]
    angle = math.radians(door_angle_deg)
    door = _rotated_box((door_x, y_div + t, t), (door_width - 0.02, door_thickness, door_height - 0.02),
                        angle)
    parts.append(_part("door", [door]))
    tx, ty = 2.6, 2.5
    if table:
        parts.append(_part("table", _table(tx, ty, 1.8, 1.0, 0.58, floor=t)))
    gap_lo = _arr(door_x + door_width * math.cos(angle) - 0.1, y_div - 0.05, t)
    gap_hi = _arr(door_x + door_width + 0.05, y_div + t + door_width * math.sin(angle), t + door_height)
    back_y = y_div + t + back_depth / 2
    return SampleScene(
        name="ajar_door", parts=tuple(parts),
        light=_arr(room_width / 2, back_y + 0.8, height - t - 0.3),
        camera=_arr(room_width / 2, t + 0.8, 1.6),
        camera_target=_arr(door_x + door_width / 2, y_div, 1.2),
        points={
            "back_room": _arr(door_x + door_width + 1.2, back_y, 1.2),
            "back_room_behind_door": _arr(room_width * 0.3, back_y, 1.4),
            "main_room": _arr(room_width / 2, t + main_depth * 0.7, 1.5),
            "under_table": _arr(tx + 0.9, ty + 0.5, t + 0.26),
            "light": _arr(room_width / 2, back_y + 0.8, height - t - 0.3),
        },
        passages={"door_gap": (gap_lo, gap_hi),
                  "doorway": (_arr(door_x, y_div, t),
                              _arr(door_x + door_width, y_div + t + door_width * math.sin(angle)
                                   + door_thickness, t + door_height)),
                  "under_table": (_arr(tx, ty, t), _arr(tx + 1.8, ty + 1.0, t + 0.52))},
        areas={"main_room": (_arr(t, t, t), _arr(room_width - t, y_div, height - t)),
               "back_room": (_arr(t, y_div + t, t), _arr(room_width - t, sy - t, height - t)),
               "under_table": (_arr(tx, ty, t), _arr(tx + 1.8, ty + 1.0, t + 0.52))},
        params=params, narrowest_passage=door_width * math.sin(angle))


def corridor(*, hall_length=12.0, hall_depth=7.6, hall_height=4.6, corridor_width=1.8,
             corridor_height=2.4, wall=0.2, divider=0.3, exit_width=0.6, exit_height=2.0,
             exits=(3.0, 6.0, 9.0)) -> SampleScene:
    """A long, low corridor beside a large hall, joined to it only by narrow exits.

    The corridor runs along x; its ceiling is a solid slab from ``corridor_height`` up to the
    hall's ceiling. ``exits`` are the x centres (measured from the inner west wall) of the
    doorways in the dividing wall.
    """
    params = dict(hall_length=hall_length, hall_depth=hall_depth, hall_height=hall_height,
                  corridor_width=corridor_width, corridor_height=corridor_height, wall=wall,
                  divider=divider, exit_width=exit_width, exit_height=exit_height,
                  exits=tuple(exits))
    t = wall
    sx = t + hall_length + t
    y_div = t + hall_depth
    y_cor = y_div + divider
    sy = y_cor + corridor_width + t
    sz = t + hall_height + t
    shell = _shell((sx, sy, sz), t)
    holes = [(t + c - exit_width / 2, t + c + exit_width / 2, t, t + exit_height) for c in exits]
    div = _wall_x(t, sx - t, y_div, y_cor, t, sz - t, holes)
    slab = [box((t, y_cor, t + corridor_height), (sx - t, sy - t, sz - t))]
    parts = (_part("walls", shell + div + slab),)
    cy = y_cor + corridor_width / 2
    passages = {f"exit_{i + 1}": (_arr(h[0], y_div, t), _arr(h[1], y_cor, h[3]))
                for i, h in enumerate(holes)}
    return SampleScene(
        name="corridor", parts=parts,
        light=_arr(sx / 2, t + hall_depth * 0.4, sz - t - 0.6),
        camera=_arr(t + 0.6, cy, 1.6),
        camera_target=_arr(sx - t, cy, 1.4),
        points={
            "corridor": _arr(t + (exits[0] + exits[1]) / 2, y_cor + corridor_width - 0.3, 1.2),
            "corridor_mid": _arr(t + exits[1] + 1.5, cy, 1.2),
            "hall": _arr(sx / 2, t + hall_depth / 2, 2.0),
            "light": _arr(sx / 2, t + hall_depth * 0.4, sz - t - 0.6),
        },
        passages=passages,
        areas={"hall": (_arr(t, t, t), _arr(sx - t, y_div, sz - t)),
               "corridor": (_arr(t, y_cor, t), _arr(sx - t, sy - t, t + corridor_height))},
        params=params, narrowest_passage=exit_width)


def church(*, length=20.0, nave_width=5.6, aisle_width=2.8, nave_height=8.0, aisle_height=4.0,
           wall=0.2, column=0.5, column_spacing=2.0, chapel_length=2.8, arch_width=1.0,
           arch_height=2.6) -> SampleScene:
    """A tall nave between two low side aisles behind rows of columns, and a chapel.

    The columns stand on the aisle/nave boundary every ``column_spacing`` metres; above the
    aisles a solid block reaches the nave's ceiling (aisle roof and clerestory wall). The chapel
    closes the east end of the south aisle behind a wall with one narrow arch, and a solid wall
    separates it from the nave.
    """
    params = dict(length=length, nave_width=nave_width, aisle_width=aisle_width,
                  nave_height=nave_height, aisle_height=aisle_height, wall=wall, column=column,
                  column_spacing=column_spacing, chapel_length=chapel_length,
                  arch_width=arch_width, arch_height=arch_height)
    t = wall
    c = column
    sx = t + length + t
    sy = t + aisle_width + c + nave_width + c + aisle_width + t
    sz = t + nave_height + t
    ys0, ys1 = t + aisle_width, t + aisle_width + c            # south column line
    yn0, yn1 = ys1 + nave_width, ys1 + nave_width + c          # north column line
    za = t + aisle_height
    boxes = _shell((sx, sy, sz), t)
    # aisle roofs + clerestory walls, spanning the column lines
    boxes.append(box((t, t, za), (sx - t, ys1, sz - t)))
    boxes.append(box((t, yn0, za), (sx - t, sy - t, sz - t)))
    x_chapel = sx - t - chapel_length                           # chapel occupies [x_chapel, sx - t]
    cols = []
    x = t + column_spacing
    while x + c / 2 < x_chapel - t - 0.3:
        cols.append(box((x - c / 2, ys0, t), (x + c / 2, ys1, za)))
        x += column_spacing
    x = t + column_spacing
    while x + c / 2 < sx - t - 0.3:
        cols.append(box((x - c / 2, yn0, t), (x + c / 2, yn1, za)))
        x += column_spacing
    ym = t + aisle_width / 2
    chapel = _wall_y(x_chapel - t, x_chapel, t, ys0, t, za,
                     holes=[(ym - arch_width / 2, ym + arch_width / 2, t, t + arch_height)])
    chapel.append(box((x_chapel - t, ys0, t), (sx - t, ys1, za)))   # chapel / nave wall
    parts = (_part("walls", boxes + chapel), _part("columns", cols))
    yc = (ys1 + yn0) / 2
    return SampleScene(
        name="church", parts=parts,
        light=_arr((x_chapel + sx - t) / 2, ym, za - 0.6),
        camera=_arr(t + 1.0, yc, 1.7),
        camera_target=_arr(sx - t, yc, 3.0),
        points={
            "nave": _arr(sx / 2, yc, 2.0),
            "south_aisle": _arr(sx / 2, ym, 1.5),
            "north_aisle": _arr(sx / 2, yn1 + aisle_width / 2, 1.5),
            "chapel": _arr((x_chapel + sx - t) / 2, ym, 1.5),
            "light": _arr((x_chapel + sx - t) / 2, ym, za - 0.6),
        },
        passages={"chapel_arch": (_arr(x_chapel - t, ym - arch_width / 2, t),
                                  _arr(x_chapel, ym + arch_width / 2, t + arch_height)),
                  "south_columns": (_arr(t, ys0, t), _arr(x_chapel - t, ys1, za)),
                  "north_columns": (_arr(t, yn0, t), _arr(sx - t, yn1, za))},
        areas={"nave": (_arr(t, ys1, t), _arr(sx - t, yn0, sz - t)),
               "south_aisle": (_arr(t, t, t), _arr(x_chapel - t, ys0, za)),
               "north_aisle": (_arr(t, yn1, t), _arr(sx - t, sy - t, za)),
               "chapel": (_arr(x_chapel, t, t), _arr(sx - t, ys0, za))},
        params=params, narrowest_passage=min(arch_width, column_spacing - column))


_BUILDERS = {"ajar_door": ajar_door, "corridor": corridor, "church": church}


def sample_scene(name: str, **params) -> SampleScene:
    """Build a sample scene by name (one of :data:`SAMPLE_NAMES`), with optional parameters."""
    if name not in _BUILDERS:
        raise ValueError(f"unknown sample scene {name!r}; choose one of {SAMPLE_NAMES}")
    return _BUILDERS[name](**params)
