"""A generated family of rooms with a table, for the region hierarchy's nook rule.

:func:`table_room` builds one closed room with one table on four legs, optionally with aprons
(boards under the top) on some of its sides; :func:`random_table_room` draws its proportions.
The space under the table is a space of its own (the paper's Fig. 6) when it is lower than
half the room and open on two sides or more. World metres, Z up; tests and benchmarks only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .parts import box, box_shell, merge_boxes, table

#: The sides an apron may close, in the order (-y, +y, -x, +x).
SIDES = ("south", "north", "west", "east")


@dataclass(frozen=True)
class TableRoom:
    """A room with a table: its mesh, a point under the table and one high in the room."""

    vertices: np.ndarray = field(repr=False)
    triangles: np.ndarray = field(repr=False)
    under: np.ndarray = field(repr=False)
    room: np.ndarray = field(repr=False)
    height_share: float   # the table's height over the room's inner height
    open_sides: int       # the sides without an apron


def table_room(room=(4.5, 4.0, 3.0), top=(1.6, 0.9, 0.75), at=(1.2, 1.4), aprons=(), drop=0.2,
               wall=0.2) -> TableRoom:
    """A closed room of outer size ``room`` (walls ``wall`` thick) and a table: ``top`` =
    (length, width, height), its corner ``at`` (x, y) on the floor, aprons ``drop`` metres deep
    on the ``aprons`` sides (names of :data:`SIDES`)."""
    sx, sy, sz = room
    (x0, y0), (length, width, height) = at, top
    if x0 < wall or y0 < wall or x0 + length > sx - wall or y0 + width > sy - wall:
        raise ValueError(f"the table {top} at {at} does not fit in the room {room}")
    boxes = box_shell(room, wall) + table((x0, y0), (length, width, height), floor=wall)
    z1 = wall + height - 0.06  # the top's underside
    z0, t = z1 - drop, 0.03
    x1, y1 = x0 + length, y0 + width
    boards = {"south": ((x0, y0, z0), (x1, y0 + t, z1)), "north": ((x0, y1 - t, z0), (x1, y1, z1)),
              "west": ((x0, y0, z0), (x0 + t, y1, z1)), "east": ((x1 - t, y0, z0), (x1, y1, z1))}
    boxes += [box(*boards[s]) for s in aprons]
    v, f = merge_boxes(boxes)
    under = np.array([x0 + length / 2, y0 + width / 2, wall + 0.3 * height])
    high = np.array([wall + 0.2, wall + 0.2, sz / 2])
    return TableRoom(v, f, under, high, height / (sz - 2 * wall), 4 - len(set(aprons)))


def random_table_room(rng) -> TableRoom:
    """A :func:`table_room` of random proportions: rooms 3.5-6 x 3.5-6 x 2.6-3.6 m, tables
    0.8-2.2 x 0.6-1.2 m and 0.45-1.1 m high, at least 0.4 m from the walls, with aprons
    10-60 % of the table's height deep on none, one or two sides."""
    sx, sy, sz = rng.uniform(3.5, 6), rng.uniform(3.5, 6), rng.uniform(2.6, 3.6)
    length, width, height = rng.uniform(0.8, 2.2), rng.uniform(0.6, 1.2), rng.uniform(0.45, 1.1)
    at = rng.uniform(0.6, sx - 0.6 - length), rng.uniform(0.6, sy - 0.6 - width)
    aprons = tuple(SIDES[i] for i in rng.permutation(4)[:int(rng.integers(0, 3))])
    return table_room((sx, sy, sz), (length, width, height), at, aprons, rng.uniform(0.1, 0.6) * height)
