"""Blender scenes for the light-portal benchmark and tests: a sample scene in bpy, a world, Cycles.

Needs the ``bpy`` module (``import bpy`` before this). Kept apart from ``bench/light_portals.py``
so the add-on tests can build the same scenes.
"""

from __future__ import annotations

import os
import tempfile
import time

import bpy
import numpy as np

from tools import openportals

openportals.load()  # the extension as Blender loads it: its sample builder, its operators
from openportals.openportals_addon import sample_scene  # noqa: E402


def build(sample, *, world="uniform", lamp=False):
    """An empty file holding ``sample``'s parts (a core SampleScene), its camera and a world:
    the add-on's sample builder, with the benchmark's wide lens and a 300 W lamp."""
    bpy.ops.wm.read_homefile(use_empty=True)  # keeps the add-on enabled (factory settings would not)
    scene = bpy.context.scene
    sample_scene.build(scene, sample, lamp=lamp, world=world)
    scene.camera.data.lens = 18
    for light in bpy.data.lights:
        light.energy = 300.0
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
