"""A generated family of basilicas: a tall nave between two low aisles behind arcades, a transept
across its east end and a chancel beyond it.

The hard case of real cathedrals (the aisles that join the nave at one resolution and not the
next): the aisles open onto the nave through every bay of the arcade, so the open share of the
wall between them is large, and what sets them apart is the headroom (the aisles' ceiling is far
below the nave's) and the arcade's lintels (the wall left over each arch, under the aisle roof).
:func:`basilica` builds one, :func:`random_basilica` draws its proportions. World metres, Z up;
tests and benchmarks only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .parts import box, merge_boxes, wall_x, wall_y


@dataclass(frozen=True)
class Basilica:
    """A basilica's mesh, a point in each of its named spaces, and the proportions that decide
    whether a voxel grid can see them (metres)."""

    vertices: np.ndarray = field(repr=False)
    triangles: np.ndarray = field(repr=False)
    spaces: dict = field(repr=False)   # {"nave", "north_aisle", "south_aisle", "north_transept", "south_transept",
    #                                     "chancel"}: a point (3,) in each
    lintel: float                      # the wall left over each arcade arch, under the aisle roof
    bay: float                         # the width of an arcade arch (between two columns)
    headroom: float                    # the nave's inner height over the aisles'


@dataclass(frozen=True)
class Plan:
    """A basilica's proportions (inner metres): nave and aisle widths and heights, the bays (their
    count and width, the columns' side, the arches' lintel), the transept's width and its arms'
    length beyond the aisles, the chancel's length, the walls' thickness."""

    nave: tuple = (6.0, 12.0)          # width, height
    aisle: tuple = (3.0, 6.0)          # width, height
    bays: int = 6
    bay: float = 3.0                   # the arch between two columns
    column: float = 0.8
    lintel: float = 1.0
    transept: tuple = (6.0, 3.0)       # width (along the nave), arm length beyond the aisles
    chancel: float = 6.0
    wall: float = 0.5


def basilica(plan: Plan = Plan()) -> Basilica:
    """The basilica of ``plan``: the nave runs along x from the west wall; the arcades stand on
    its two sides, ``bays`` arches each, their columns ``plan.column`` square; the aisle roof and
    the clerestory wall above it are one solid block from the aisles' ceiling to the nave's; the
    transept crosses east of the last bay, as high as the nave, its arms reaching ``transept[1]``
    beyond the aisles; the chancel continues the nave east of the crossing."""
    p, t = plan, plan.wall
    (wn, hn), (wa, ha) = p.nave, p.aisle
    c, z0 = p.column, t
    length = p.bays * p.bay + (p.bays + 1) * c          # the arcade, column to column
    xt0, xt1 = t + length, t + length + p.transept[0]   # the crossing
    xe = xt1 + p.chancel                                # the chancel's east wall
    ys0, ys1 = t + wa, t + wa + c                       # the south arcade line
    yn0, yn1 = ys1 + wn, ys1 + wn + c                   # the north arcade line
    sy = yn1 + wa + t
    ya0, ya1 = t - p.transept[1], sy - t + p.transept[1]  # the transept's arms, inner
    zh, zn = z0 + ha, z0 + hn
    boxes = [box((0, ya0 - t, 0), (xe + t, ya1 + t, z0)), box((0, ya0 - t, zn), (xe + t, ya1 + t, zn + t))]
    boxes += wall_y(0, t, 0, sy, z0, zn)                                     # west
    boxes += wall_y(xe, xe + t, ys1, yn0, z0, zn)                            # chancel east
    boxes += wall_x(xt1, xe + t, ys1 - t, ys1, z0, zn) + wall_x(xt1, xe + t, yn0, yn0 + t, z0, zn)  # chancel sides
    boxes += wall_y(xt1, xt1 + t, ya0 - t, ys1 - t, z0, zn) + wall_y(xt1, xt1 + t, yn0 + t, ya1 + t, z0, zn)
    boxes += wall_y(xt0 - t, xt0, ya0 - t, 0, z0, zn) + wall_y(xt0 - t, xt0, sy, ya1 + t, z0, zn)  # arms' west
    boxes += wall_x(xt0 - t, xt1 + t, ya0 - t, ya0, z0, zn) + wall_x(xt0 - t, xt1 + t, ya1, ya1 + t, z0, zn)
    boxes += wall_x(0, xt0, 0, t, z0, zn) + wall_x(0, xt0, sy - t, sy, z0, zn)  # aisles' outer walls
    for y0, y1 in ((t, ys1), (yn0, sy - t)):  # aisle roof and clerestory, up to the crossing
        boxes.append(box((t, y0, zh), (xt0, y1, zn)))
    arches = [(t + c + k * (p.bay + c), t + c + k * (p.bay + c) + p.bay, z0, zh - p.lintel) for k in range(p.bays)]
    for y0, y1 in ((ys0, ys1), (yn0, yn1)):  # the arcades: columns and the wall over the arches
        boxes += wall_x(t, xt0, y0, y1, z0, zh, arches)
    yc = (ys1 + yn0) / 2
    xm = t + length / 2
    spaces = {"nave": np.array([xm, yc, z0 + hn / 2]),
              "south_aisle": np.array([xm, t + wa / 2, z0 + ha / 2]),
              "north_aisle": np.array([xm, yn1 + wa / 2, z0 + ha / 2]),
              "south_transept": np.array([(xt0 + xt1) / 2, ya0 + p.transept[1] / 2, z0 + hn / 2]),
              "north_transept": np.array([(xt0 + xt1) / 2, ya1 - p.transept[1] / 2, z0 + hn / 2]),
              "chancel": np.array([(xt1 + xe) / 2, yc, z0 + hn / 2])}
    v, f = merge_boxes(boxes)
    return Basilica(v, f, spaces, float(p.lintel), float(p.bay), float(hn / ha))


def random_basilica(rng) -> Basilica:
    """A :func:`basilica` of random proportions: a nave 5-9 m wide and 9-16 m high, aisles 2.5-4.5 m
    wide and 1/2.6-1/1.6 of the nave's height, 4-7 bays 2.5-4 m wide on columns 0.5-1 m square,
    arch lintels 0.5-1.5 m deep, a transept 5-9 m wide with arms 2-5 m beyond the aisles, a
    chancel 4-8 m long, walls 0.4-0.8 m thick."""
    hn = rng.uniform(9, 16)
    return basilica(Plan(nave=(rng.uniform(5, 9), hn), aisle=(rng.uniform(2.5, 4.5), hn / rng.uniform(1.6, 2.6)),
                         bays=int(rng.integers(4, 8)), bay=rng.uniform(2.5, 4), column=rng.uniform(0.5, 1.0),
                         lintel=rng.uniform(0.5, 1.5), transept=(rng.uniform(5, 9), rng.uniform(2, 5)),
                         chancel=rng.uniform(4, 8), wall=rng.uniform(0.4, 0.8)))
