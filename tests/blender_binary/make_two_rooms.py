"""Run inside Blender: build two rooms joined by a door from cubes and save the .blend.

    blender -b --factory-startup --python make_two_rooms.py -- OUT.blend

Two 4 x 4 x 3 m rooms side by side along x, closed by floor, ceiling and outer walls, separated
by a 0.2 m partition with a 1 x 2 m door in its middle. Every piece is a closed box mesh.
"""
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]

bpy.ops.wm.read_factory_settings(use_empty=True)

T = 0.2  # wall thickness
L, W, H = 8.2, 4.0, 3.0  # inner extent: room A x in [0, 4], partition [4, 4.2], room B [4.2, 8.2]
DOOR_W, DOOR_H = 1.0, 2.0


def box(name, x0, x1, y0, y1, z0, z1):
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2))
    ob = bpy.context.active_object
    ob.name = name
    ob.scale = (x1 - x0, y1 - y0, z1 - z0)
    return ob


box("Floor", -T, L + T, -T, W + T, -T, 0)
box("Ceiling", -T, L + T, -T, W + T, H, H + T)
box("WallWest", -T, 0, 0, W, 0, H)
box("WallEast", L, L + T, 0, W, 0, H)
box("WallSouth", -T, L + T, -T, 0, 0, H)
box("WallNorth", -T, L + T, W, W + T, 0, H)
y0, y1 = (W - DOOR_W) / 2, (W + DOOR_W) / 2
box("PartitionSouth", 4.0, 4.0 + T, 0, y0, 0, H)
box("PartitionNorth", 4.0, 4.0 + T, y1, W, 0, H)
box("Lintel", 4.0, 4.0 + T, y0, y1, DOOR_H, H)
bpy.ops.object.select_all(action="SELECT")
bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)

# A camera and a light so the scene also renders and looks like a scene in the GUI.
bpy.ops.object.camera_add(location=(2.0, 2.0, 1.6), rotation=(1.5708, 0, -1.5708))
bpy.context.scene.camera = bpy.context.active_object
bpy.ops.object.light_add(type="POINT", location=(2.0, 2.0, 2.5))

bpy.ops.wm.save_as_mainfile(filepath=out)
print("saved", out, len([o for o in bpy.data.objects if o.type == "MESH"]), "meshes")
