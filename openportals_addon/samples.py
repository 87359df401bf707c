"""A built-in sample scene (the paper's Ajar Door, simplified): two rooms joined by a door left
slightly open, a table in the main room. Used by the demo when no .blend is given, and by tests."""

import bpy
import numpy as np

_BOX_FACES = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


def box_mesh(name, lo, hi):
    v = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    me = bpy.data.meshes.new(name)
    me.from_pydata(v, [], _BOX_FACES)
    me.update()
    return me


def add_box(scene, name, lo, hi, collection=None):
    ob = bpy.data.objects.new(name, box_mesh(name, lo, hi))
    (collection or scene.collection).objects.link(ob)
    return ob


def ajar_door(scene=None, collection=None):
    """Walls 0.1 thick; main room 6 x 4, back room 3 x 4, height 2.5; a 1 m doorway, door ajar."""
    scene = scene or bpy.context.scene
    t, H = 0.1, 2.5
    parts = {
        "Floor": ((0, 0, -t), (9, 4, 0)), "Ceiling": ((0, 0, H), (9, 4, H + t)),
        "Wall South": ((0, -t, 0), (9, 0, H)), "Wall North": ((0, 4, 0), (9, 4 + t, H)),
        "Wall West": ((-t, 0, 0), (0, 4, H)), "Wall East": ((9, 0, 0), (9 + t, 4, H)),
        "Partition A": ((6, 0, 0), (6 + t, 1.5, H)), "Partition B": ((6, 2.5, 0), (6 + t, 4, H)),
        "Lintel": ((6, 1.5, 2.1), (6 + t, 2.5, H)),
        "Table Top": ((2, 1.2, 0.75), (4, 2.8, 0.8)),
        "Table Leg 1": ((2, 1.2, 0), (2.1, 1.3, 0.75)), "Table Leg 2": ((3.9, 1.2, 0), (4, 1.3, 0.75)),
        "Table Leg 3": ((2, 2.7, 0), (2.1, 2.8, 0.75)), "Table Leg 4": ((3.9, 2.7, 0), (4, 2.8, 0.75)),
    }
    obs = [add_box(scene, n, np.array(lo, float), np.array(hi, float), collection) for n, (lo, hi) in parts.items()]
    # The door, hinged on the partition at y = 1.5, swung 17 degrees into the back room: ajar.
    door = add_box(scene, "Door", np.zeros(3), np.array([0.05, 0.95, 2.1]), collection)
    door.location = (6 + t, 1.5, 0.0)
    door.rotation_euler = (0.0, 0.0, -0.3)
    return obs + [door]
