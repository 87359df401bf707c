"""The frame of a building that is not square to the world's axes, where its openings are measured.

The openings are measured on the voxel grid, whose axes are the world's: a wall turned a few
degrees crosses the voxels as a staircase, its hole is no longer a clean tunnel, and none is
found (the daylit sample turned 5 degrees about z gave 0 of its 4 openings at 160 voxels, 1 of 4
at 15 degrees). Buildings are mostly square to themselves, though: their walls follow two
perpendicular horizontal directions. :func:`wall_frame` finds that turn from the triangles'
normals; :func:`core.extract_light_portals` turns the mesh onto the axes, voxelizes and
analyses it there, measures and snaps the openings (:func:`core.light_portals`), and turns the
rectangles back into the world with :func:`turned`.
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
    back = turn(angle)

    def world(r):
        return replace(r, centre=back @ r.centre, normal=back @ r.normal, u=back @ r.u, v=back @ r.v)
    return replace(portals, exterior=tuple(map(world, portals.exterior)), interior=tuple(map(world, portals.interior)),
                   frame=float(angle))
