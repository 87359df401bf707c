"""A generated family of castles: low rooms on a grid, each joined to its neighbours by a wide arch.

The hard case of the region hierarchy on real architecture: under a low ceiling a room's largest
ball is bounded by the ceiling, so the ball in a wide arch is nearly as large as the room's, and
a ratio of ball radii does not see that the arch narrows the space. What does is the arch's
lintel, the wall left over it (VoxIR's rule: an opening whose top lies at least 0.2 m below the
ceilings on both sides is a boundary). :func:`castle` builds one, :func:`random_castle` draws its
proportions. World metres, Z up; tests and benchmarks only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .parts import box, merge_boxes, wall_x, wall_y


@dataclass(frozen=True)
class Castle:
    """A castle's mesh and the centre of each of its rooms."""

    vertices: np.ndarray = field(repr=False)
    triangles: np.ndarray = field(repr=False)
    rooms: dict = field(repr=False)    # {"room_i_j": centre (3,)}
    height: float                      # the rooms' inner height
    narrowest: float                   # the narrowest arch's width
    lintel: float                      # the shallowest arch's lintel depth


def castle(widths=(5.0, 6.0, 5.0), depths=(5.0, 4.5), height=2.6, wall=0.4, share=0.7, lintel=0.4) -> Castle:
    """Rooms on a grid of columns ``widths`` by rows ``depths`` (inner metres), all ``height``
    high, walls ``wall`` thick; between every two neighbours an arch ``share`` of the shared
    wall's length wide, centred in it, from the floor to ``lintel`` metres under the ceiling
    (``share`` and ``lintel`` may be one value or one per arch, in the order the arches are made:
    along x first, then along y)."""
    widths, depths, t = np.asarray(widths, float), np.asarray(depths, float), wall
    xs = np.concatenate([[0.0], np.cumsum(widths + t)])  # wall k spans [xs[k], xs[k] + t]
    ys = np.concatenate([[0.0], np.cumsum(depths + t)])
    sx, sy, z0, z1 = xs[-1] + t, ys[-1] + t, t, t + height
    arches = (len(widths) - 1) * len(depths) + len(widths) * (len(depths) - 1)
    shares, lintels = np.broadcast_to(share, arches), np.broadcast_to(lintel, arches)
    boxes = [box((0, 0, 0), (sx, sy, z0)), box((0, 0, z1), (sx, sy, z1 + t))]
    boxes += wall_y(0, t, 0, sy, z0, z1) + wall_y(sx - t, sx, 0, sy, z0, z1)
    boxes += wall_x(0, sx, 0, t, z0, z1) + wall_x(0, sx, sy - t, sy, z0, z1)
    arch = iter(zip(shares, lintels))
    widest = []

    def holes(starts, lengths):  # an arch centred in each room's stretch of the wall
        out = []
        for s0, length in zip(starts, lengths):
            share_k, lintel_k = next(arch)
            c, w = s0 + t + length / 2, share_k * length
            out.append((c - w / 2, c + w / 2, z0, z1 - lintel_k))
            widest.append(w)
        return out
    for i in range(1, len(widths)):  # the inner walls across x, an arch into each row's room
        boxes += wall_y(xs[i], xs[i] + t, t, sy - t, z0, z1, holes(ys, depths))
    for j in range(1, len(depths)):  # the inner walls across y
        boxes += wall_x(t, sx - t, ys[j], ys[j] + t, z0, z1, holes(xs, widths))
    narrowest = min(widest)
    rooms = {f"room_{i}_{j}": np.array([xs[i] + t + wd / 2, ys[j] + t + d / 2, z0 + height / 2])
             for i, wd in enumerate(widths) for j, d in enumerate(depths)}
    v, f = merge_boxes(boxes)
    return Castle(v, f, rooms, float(height), float(narrowest), float(np.min(lintels)))


def random_castle(rng) -> Castle:
    """A :func:`castle` of random proportions: two rows of two to four rooms, each 4-7 x 4-7 m,
    2.4-3.2 m high, walls 0.3-0.6 m thick, arches 50-85 % of their wall wide with lintels
    0.25-0.8 m deep, each arch drawn on its own."""
    cols = int(rng.integers(2, 5))
    widths, depths = rng.uniform(4, 7, cols), rng.uniform(4, 7, 2)
    arches = (cols - 1) * 2 + cols
    return castle(widths, depths, rng.uniform(2.4, 3.2), rng.uniform(0.3, 0.6),
                  rng.uniform(0.5, 0.85, arches), rng.uniform(0.25, 0.8, arches))
