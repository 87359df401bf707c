"""The pieces the sample scenes are built of: boxes, walls with holes, shells, tables, door leaves."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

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
class Proportions:
    """The base of a sample scene's proportions (its builder's keywords): sequences are kept
    as tuples, so that ``SampleScene.params`` rebuilds the scene exactly."""

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, (list, np.ndarray)):
                object.__setattr__(self, f.name, tuple(np.asarray(value).tolist()))


def box(lo, hi):
    """Vertices (8, 3) and outward triangles (12, 3) of the axis-aligned box [lo, hi]."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if np.any(hi <= lo):
        raise ValueError(f"empty box {lo} - {hi}")
    bits = np.array([[(c >> a) & 1 for a in range(3)] for c in range(8)], float)
    return lo + bits * (hi - lo), _BOX_TRIS.copy()


def merge_boxes(boxes):
    """One mesh (vertices, triangles) of several ``(vertices, triangles)`` boxes."""
    vs, ts, base = [], [], 0
    for v, t in boxes:
        vs.append(v)
        ts.append(t + base)
        base += len(v)
    return np.concatenate(vs), np.concatenate(ts).astype(np.int32)


def part(name, boxes):
    """A named :class:`Part` made of boxes."""
    v, t = merge_boxes(boxes)
    return Part(name, v, t)


def wall_x(x0, x1, y0, y1, z0, z1, holes=()):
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


def wall_y(x0, x1, y0, y1, z0, z1, holes=()):
    """A wall spanning y in [y0, y1] (normal along x), with holes (ya, yb, za, zb)."""
    out = wall_x(y0, y1, x0, x1, z0, z1, holes)
    swapped = []
    for v, t in out:
        v = v[:, [1, 0, 2]]
        swapped.append((v, t[:, [0, 2, 1]]))  # swapping two axes flips orientation
    return swapped


def box_shell(size, t):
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


def rotated_box(hinge, size, angle):
    """A box of ``size`` with its -x, -y, -z corner at ``hinge``, rotated by ``angle`` about z."""
    v, t = box((0, 0, 0), size)
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    return v @ rot.T + np.asarray(hinge, float), t


def table(corner, size, top=0.06, leg=0.08, floor=0.0):
    """A table on four legs: ``corner`` = (x0, y0), ``size`` = (length, width, height), metres."""
    (x0, y0), (length, width, height) = corner, size
    x1, y1 = x0 + length, y0 + width
    z_top = floor + height
    legs = [box((x, y, floor), (x + leg, y + leg, z_top - top))
            for x in (x0, x1 - leg) for y in (y0, y1 - leg)]
    return legs + [box((x0, y0, z_top - top), (x1, y1, z_top))]


def arr(*xyz):
    """A float point (or vector) from its coordinates."""
    return np.array(xyz, float)
