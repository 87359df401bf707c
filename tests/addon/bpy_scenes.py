"""Scenes built with plain ``bpy.data`` calls (no operators, no add-on helpers), so they build
the same way on every Blender the version matrix runs (4.2 LTS to 5.2 LTS)."""

import numpy as np

#: The 12 triangles of a box, as indices into :func:`box_vertices`' 8 corners.
BOX_FACES = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]

T = 0.2  # wall thickness
ROOMS = (8.2, 4.0, 3.0)  # inner extent: room A x in [0, 4], partition [4, 4.2], room B [4.2, 8.2]


def box_vertices(lo, hi):
    """The 8 corners of the axis-aligned box ``lo``-``hi``, corner ``i`` at bit pattern ``i``."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return [tuple(np.where([i & 4, i & 2, i & 1], hi, lo)) for i in range(8)]


def add_mesh(bpy, scene, name, vertices, faces):
    """Link a new mesh object ``name`` made of ``vertices`` and ``faces`` into ``scene``."""
    me = bpy.data.meshes.new(name)
    me.from_pydata([tuple(map(float, v)) for v in vertices], [], [tuple(map(int, f)) for f in faces])
    me.update()
    ob = bpy.data.objects.new(name, me)
    scene.collection.objects.link(ob)
    return ob


def add_box(bpy, scene, name, lo, hi):
    return add_mesh(bpy, scene, name, box_vertices(lo, hi), BOX_FACES)


def two_rooms(bpy, scene):
    """Two 4 x 4 x 3 m rooms side by side along x, closed by floor, ceiling and outer walls and
    joined by a 1 x 2 m door in a 0.2 m partition (the binary tier's make_two_rooms.py)."""
    L, W, H = ROOMS
    y0, y1 = (W - 1.0) / 2, (W + 1.0) / 2
    parts = {
        "Floor": ((-T, -T, -T), (L + T, W + T, 0)), "Ceiling": ((-T, -T, H), (L + T, W + T, H + T)),
        "WallWest": ((-T, 0, 0), (0, W, H)), "WallEast": ((L, 0, 0), (L + T, W, H)),
        "WallSouth": ((-T, -T, 0), (L + T, 0, H)), "WallNorth": ((-T, W, 0), (L + T, W + T, H)),
        "PartitionSouth": ((4.0, 0, 0), (4.0 + T, y0, H)), "PartitionNorth": ((4.0, y1, 0), (4.0 + T, W, H)),
        "Lintel": ((4.0, y0, 2.0), (4.0 + T, y1, H)),
    }
    return [add_box(bpy, scene, n, lo, hi) for n, (lo, hi) in parts.items()]


def snapshot_all(bpy):
    """The name of every datablock in every ``bpy.data`` collection, and the scene's results:
    what a failed run must leave exactly as it was."""
    out = {}
    for attr in dir(bpy.data):
        coll = getattr(bpy.data, attr, None)
        if isinstance(coll, bpy.types.bpy_prop_collection) and attr not in ("window_managers", "workspaces",
                                                                               "screens"):
            try:
                out[attr] = sorted(x.name for x in coll)
            except (AttributeError, TypeError):
                continue
    p = bpy.context.scene.openportals
    out["stats"], out["ray_stats"] = p.stats_json, p.ray_stats_json
    return out
