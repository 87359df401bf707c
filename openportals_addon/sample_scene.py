"""Sample scenes as Blender data: the parts of a :class:`core.scenes.SampleScene` as mesh
objects, with its camera and light.

Imports only bpy and NumPy, so ``tools/make_sample_blends.py`` loads this file by path inside
a stock Blender (which has no connected-components-3d, and so cannot import the core) and the
committed sample .blend files and the add-on's built-in sample are built by the same code.
"""

import math

import bpy
import numpy as np

_BOX_FACES = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


def add_mesh(name, vertices, faces, collection):
    """A mesh object from plain arrays, linked into ``collection``."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(np.asarray(vertices, float).tolist(), [], np.asarray(faces).tolist())
    mesh.validate()
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    collection.objects.link(obj)
    return obj


def add_box(scene, name, lo, hi, collection=None):
    """An axis-aligned box object [lo, hi] in ``collection`` (default: the scene's own)."""
    v = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    return add_mesh(name, v, _BOX_FACES, collection or scene.collection)


def _look_at_euler(eye, target):
    """Euler XYZ rotation that points a Blender camera (looking down its -Z) from eye at target."""
    d = np.asarray(target, float) - np.asarray(eye, float)
    yaw = math.atan2(d[1], d[0]) - math.pi / 2
    pitch = math.atan2(d[2], math.hypot(d[0], d[1]))
    return (math.pi / 2 + pitch, 0.0, yaw)


def set_world(scene, kind="uniform", strength=1.0):
    """Give ``scene`` a new world: a uniform white sky (``"uniform"``), a Sky Texture (``"sky"``)
    or black (``"black"``)."""
    world = bpy.data.worlds.new(f"World {kind}")
    scene.world = world
    if world.node_tree is None:  # Blender < 5 makes worlds without nodes
        world.use_nodes = True
    nt = world.node_tree
    bg = next(n for n in nt.nodes if n.type == "BACKGROUND")
    if kind == "black":
        bg.inputs["Strength"].default_value = 0.0
    elif kind == "uniform":
        bg.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        bg.inputs["Strength"].default_value = strength
    elif kind == "sky":
        sky = nt.nodes.new("ShaderNodeTexSky")
        kinds = {i.identifier for i in sky.bl_rna.properties["sky_type"].enum_items}
        sky.sky_type = "HOSEK_WILKIE" if "HOSEK_WILKIE" in kinds else "NISHITA"
        sky.sun_direction = (0.3, -0.6, 0.74)   # the sun above the south windows
        if hasattr(sky, "sun_disc"):  # no sun is meant to be seen: since Blender 5.0 Cycles sends most
            sky.sun_disc = False      # sky samples to the disc when the flag is set, to a plain patch of sky
        nt.links.new(sky.outputs["Color"], bg.inputs["Color"])
        bg.inputs["Strength"].default_value = strength
    else:
        raise ValueError(f"unknown world {kind!r}; choose uniform, sky or black")
    return world


def build(scene, sample, collection=None, *, lamp=None, world=None):
    """Make ``sample``'s parts, camera and its lamp or sky in ``scene``; returns the mesh objects.

    ``lamp`` (default: unless the sample is lit by the sky) adds its point light; ``world``
    (default: ``"uniform"`` for a sample lit by the sky, else the scene's world is left alone)
    sets the world (:func:`set_world`). The scene keeps the sample's name and parameters
    (custom properties) so a reader can rebuild it, the narrowest passage's width, which the
    command line's demo uses to choose a resolution that keeps it open, and that its parts are
    closed solids (``openportals_fill``: the demo fills them, so the air sealed inside a wall is
    no region).
    """
    lamp = not sample.world if lamp is None else lamp
    world = ("uniform" if sample.world else None) if world is None else world
    coll = collection or scene.collection
    obs = [add_mesh(p.name, p.vertices, p.triangles, coll) for p in sample.parts]
    cam_data = bpy.data.cameras.new("Camera")
    cam_data.lens = 24
    cam = bpy.data.objects.new("Camera", cam_data)
    cam.location = tuple(sample.camera)
    cam.rotation_euler = _look_at_euler(sample.camera, sample.camera_target)
    coll.objects.link(cam)
    scene.camera = cam
    if lamp:
        light_data = bpy.data.lights.new("Light", type="POINT")
        light_data.energy = 500.0
        light_data.shadow_soft_size = 0.1
        light = bpy.data.objects.new("Light", light_data)
        light.location = tuple(sample.light)
        coll.objects.link(light)
    if world:
        set_world(scene, world)
    scene["openportals_sample"] = sample.name
    scene["openportals_params"] = repr(sample.params)
    scene["openportals_fill"] = True  # every part is a closed solid: the air inside a wall is not a room
    if sample.narrowest_passage:
        scene["openportals_narrowest_opening"] = float(sample.narrowest_passage)
    return obs
