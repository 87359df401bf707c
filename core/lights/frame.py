"""The frame of a building that is not square to the world's axes, where its openings are measured.

The openings are measured on the voxel grid, whose axes are the world's: a wall turned a few
degrees crosses the voxels as a staircase, its hole is no longer a clean tunnel, and none is
found (the daylit sample turned 5 degrees about z gave 0 of its 4 openings at 160 voxels, 1 of 4
at 15 degrees). Buildings are mostly square to themselves, though: their walls follow two
perpendicular horizontal directions. :func:`wall_frame` finds that turn from the triangles'
normals; :func:`core.extract_light_portals` turns the mesh onto the axes, voxelizes and
analyses it there, measures and snaps the openings (:func:`core.light_portals`), and turns the
rectangles back into the world with :func:`turned`. Where one wall is turned on its own (a
bay, an apse's facet, a roof's slope), :func:`local_frame` finds the frame of the surfaces around
one opening, :func:`is_square` says whether it is the grid's already, and :func:`framed` brings
rectangles measured in it back.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..voxels.mesh import clean_mesh
from .portals import LightPortals

VERTICAL = 0.5      # faces whose normal's z is below this (in size) count as walls
DOMINANT = 0.2      # ... and their directions must agree this much (mean resultant of 4 theta)
# A turn below this is the world's axes: it moves a 1 m window's edge 0.2 mm (Sponza's walls
# average -0.008 degrees, OpenArena's 0.00003).
SQUARE = np.radians(0.01)
NEAR = np.radians(2.0)  # the mean is taken again over the walls within this of it
# An opening's own frame (:func:`local_frame`): rays cast around it, faces sharing a direction
# within SPREAD, a second direction within ACROSS of square to the first; a frame within
# SQUARE_LOCAL of the one measured in needs no frame of its own.
RAYS, SPREAD, ACROSS = 400, np.radians(3.0), np.radians(5.0)
SQUARE_LOCAL = np.radians(1.0)


def wall_frame(vertices, triangles) -> float:
    """The turn about z (radians, in [-pi/4, pi/4]) that brings the walls square to x and y.

    The area-weighted circular mean of four times the horizontal direction of every wall
    face's normal (four, so that walls facing +x, +y, -x, -y agree), divided by four, taken
    again over the walls within two degrees of it (a door ajar, a bay window drop out). 0.0
    when the scene has no walls, when their directions do not agree (a round tower), or when
    they are square to the axes within 0.01 degree.
    """
    mesh = clean_mesh(vertices, triangles)
    c = mesh.vertices[mesh.triangles]
    n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])          # length: twice the area
    area = np.linalg.norm(n, axis=1)
    wall = np.abs(n[:, 2]) < VERTICAL * area
    if not wall.any():
        return 0.0
    w, rot = area[wall], np.exp(4j * np.arctan2(n[wall, 1], n[wall, 0]))
    z = np.sum(w * rot)
    if abs(z) < DOMINANT * w.sum():
        return 0.0
    for _ in range(2):  # again on the walls near the mean only: a door ajar or a bay window drops out
        near = np.abs(np.angle(rot / np.exp(1j * np.angle(z)))) < 4 * NEAR
        z = np.sum(w[near] * rot[near])
    angle = float(np.angle(z)) / 4
    return 0.0 if abs(angle) < SQUARE else angle


def turn(angle):
    """The (3, 3) rotation by ``angle`` radians about z."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def turned(portals: LightPortals, angle) -> LightPortals:
    """``portals`` measured in the frame turned by ``angle`` (radians about z), in the world:
    centres, normals, u and v turned back, ``frame`` set. ``axis``, ``portals`` and ``regions``
    stay those of the frame's analysis."""
    return replace(framed(portals, turn(angle)), frame=float(angle))


def framed(portals: LightPortals, back) -> LightPortals:
    """``portals`` measured in a frame whose points ``x`` are ``back @ x`` outside it: centres,
    normals, u and v taken out of the frame by the (3, 3) rotation ``back``."""
    def world(r):
        return replace(r, centre=back @ r.centre, normal=back @ r.normal, u=back @ r.u, v=back @ r.v)
    return replace(portals, exterior=tuple(map(world, portals.exterior)), interior=tuple(map(world, portals.interior)))


def is_square(rot, tolerance=SQUARE_LOCAL) -> bool:
    """Whether the rotation ``rot`` (3, 3) only permutes and flips the axes, within ``tolerance``."""
    return bool(np.all(np.abs(np.asarray(rot)).max(axis=1) >= np.cos(tolerance)))


def _directions(n):
    """``n`` unit vectors spread evenly over the sphere (a Fibonacci lattice)."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = np.pi * (1 + 5 ** 0.5) * k
    r = np.sqrt(1 - z * z)
    return np.c_[r * np.cos(phi), r * np.sin(phi), z]


def _dominant(normals, within):
    """The axial direction (sign-free) most of ``normals`` lie within ``within`` radians of."""
    close = np.abs(normals @ normals.T) >= np.cos(within)
    i = int(close.sum(axis=1).argmax())
    near = normals[close[i]]
    d = np.sum(near * np.sign(near @ normals[i])[:, None], axis=0)
    return d / np.linalg.norm(d)


def local_frame(rays, normals, centre, radius):
    """The frame of the surfaces around ``centre``: a (3, 3) rotation whose rows are its axes, or None.

    Rays from ``centre`` in every direction, ``radius`` long, meet the surfaces nearest to it:
    around an opening, its jambs, sill and lintel and the wall's faces. The axes are the
    direction most hit faces share (their unit ``normals``, per triangle of ``rays``), then the
    one most share across it; with no second one, the vertical across the first. None where
    too few rays hit, or where only level faces do (a level frame is any turn about z).
    """
    d = _directions(RAYS)
    hit = rays.first_hit(np.broadcast_to(np.asarray(centre, float), d.shape), d, tmax=radius)
    tri = hit.triangle[hit.triangle >= 0]
    if tri.size < RAYS // 20:
        return None
    n = normals[tri]
    first = _dominant(n, SPREAD)
    across = n[np.abs(n @ first) <= np.sin(ACROSS)]
    if len(across) >= RAYS // 40:
        second = _dominant(across, SPREAD)
    elif abs(first[2]) < np.cos(ACROSS):
        second = np.array([0.0, 0.0, 1.0])
    else:
        return None
    second = second - (second @ first) * first
    second /= np.linalg.norm(second)
    return np.array([first, second, np.cross(first, second)])
