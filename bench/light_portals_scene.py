"""Blender scenes for the light-portal benchmark and tests: a sample scene in bpy, a world, Cycles.

Needs the ``bpy`` module (``import bpy`` before this). Kept apart from ``bench/light_portals.py``
so the add-on tests can build the same scenes.
"""

from __future__ import annotations

import math
import os
import tempfile
import time

import bpy
import numpy as np


def _look_at_euler(eye, target):
    d = np.asarray(target, float) - np.asarray(eye, float)
    yaw = math.atan2(d[1], d[0]) - math.pi / 2
    pitch = math.atan2(d[2], math.hypot(d[0], d[1]))
    return (math.pi / 2 + pitch, 0.0, yaw)


def set_world(scene, kind="uniform", strength=1.0):
    """A world that is a uniform white sky (``"uniform"``), a Sky Texture (``"sky"``) or black."""
    world = bpy.data.worlds.new(f"World {kind}")
    scene.world = world
    nt = world.node_tree
    bg = next(n for n in nt.nodes if n.type == "BACKGROUND")
    if kind == "black":
        bg.inputs["Strength"].default_value = 0.0
    elif kind == "uniform":
        bg.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        bg.inputs["Strength"].default_value = strength
    elif kind == "sky":
        sky = nt.nodes.new("ShaderNodeTexSky")
        sky.sky_type = "HOSEK_WILKIE"
        sky.sun_direction = (0.3, -0.6, 0.74)   # the sun above the south windows
        nt.links.new(sky.outputs["Color"], bg.inputs["Color"])
        bg.inputs["Strength"].default_value = strength
    else:
        raise ValueError(f"unknown world {kind!r}")
    return world


def build(sample, *, world="uniform", lamp=False):
    """An empty file holding ``sample``'s parts (a core SampleScene), its camera and a world."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    for part in sample.parts:
        me = bpy.data.meshes.new(part.name)
        me.from_pydata(part.vertices.tolist(), [], part.triangles.tolist())
        me.validate()
        me.update()
        scene.collection.objects.link(bpy.data.objects.new(part.name, me))
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.lens = 18
    cam.location = tuple(sample.camera)
    cam.rotation_euler = _look_at_euler(sample.camera, sample.camera_target)
    scene.collection.objects.link(cam)
    scene.camera = cam
    if lamp:
        light = bpy.data.objects.new("Lamp", bpy.data.lights.new("Lamp", "POINT"))
        light.data.energy = 300.0
        light.data.shadow_soft_size = 0.1
        light.location = tuple(sample.light)
        scene.collection.objects.link(light)
    set_world(scene, world)
    return scene


def configure(scene, samples, *, size=(96, 72), seed=0, threads=1):
    """Cycles on the CPU, fixed seed, no denoising, no adaptive sampling, a fixed thread count."""
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = samples
    c.seed = seed
    c.use_denoising = False
    c.use_adaptive_sampling = False
    c.max_bounces = 6
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.threads_mode = "FIXED"
    scene.render.threads = threads
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.view_settings.view_transform = "Standard"


def render(scene, samples, **kw):
    """Render; returns (linear RGB float array (h, w, 3), wall seconds, CPU seconds of the call).

    The CPU seconds are those of this process (all its render threads): steadier than the wall
    clock on a machine shared with other jobs.
    """
    configure(scene, samples, **kw)
    fd, path = tempfile.mkstemp(suffix=".exr")
    os.close(fd)
    scene.render.filepath = path
    t, c = time.perf_counter(), time.process_time()
    bpy.ops.render.render(write_still=True)
    seconds, cpu = time.perf_counter() - t, time.process_time() - c
    img = bpy.data.images.load(path)
    w, h = img.size
    px = np.array(img.pixels[:], np.float32).reshape(h, w, 4)[::-1, :, :3]
    bpy.data.images.remove(img)
    os.remove(path)
    return px, seconds, cpu


def rmse(a, b):
    return float(np.sqrt(np.mean((np.asarray(a, float) - np.asarray(b, float)) ** 2)))
