"""A picture of a run: the region overlays and portals from above, cut below the ceiling
(the paper's Fig. 5 view), rendered with the scene's own settings restored afterwards."""

import os

import bpy
import numpy as np

from . import objects


def cut_height(extraction):
    """World z just below the ceiling: the bottom of the highest run of voxel layers that are
    mostly scene (a ceiling or roof); just above the top scene voxel if there is none."""
    g = extraction.grid
    frac = extraction.grid.solid.mean(axis=(0, 1))
    z = np.flatnonzero(frac > 0.5)
    if len(z) == 0 or z[-1] < 0.5 * len(frac):
        k = int(np.flatnonzero(frac > 0).max()) + 1 if frac.any() else len(frac)
    else:
        k = int(z[-1])
        while k > 0 and frac[k - 1] > 0.5:
            k -= 1
    return float(g.origin[2] + (k - 0.25) * g.voxel_size)


def render_overlays(scene, extraction, path, engine="CYCLES", samples=16, size=(800, 500)):
    """Render the region overlays and portals from above, cut below the ceiling (an orthographic
    camera whose near clip plane lies inside the top voxel layer), hiding the scene's own meshes.

    Cycles on the CPU, ``samples`` samples, denoising off. The scene's settings that this
    changes are restored afterwards; a temporary camera and light are removed.
    """
    g = extraction.grid
    lo, hi = g.origin, g.origin + np.array(g.shape) * g.voxel_size
    ours = set()
    root = bpy.data.collections.get(objects.COLLECTION)
    if root is not None:
        ours = set(root.all_objects)
    hidden = [o for o in scene.objects if o not in ours and not o.hide_render]
    r = scene.render
    saved = dict(engine=r.engine, x=r.resolution_x, y=r.resolution_y, pct=r.resolution_percentage,
                 path=r.filepath, camera=scene.camera, fmt=r.image_settings.file_format)
    cam_data = bpy.data.cameras.new("OpenPortals Demo Camera")
    cam = bpy.data.objects.new("OpenPortals Demo Camera", cam_data)
    sun_data = bpy.data.lights.new("OpenPortals Demo Light", "SUN")
    sun = bpy.data.objects.new("OpenPortals Demo Light", sun_data)
    world = scene.world
    tmp_world = None
    if world is None:
        tmp_world = scene.world = bpy.data.worlds.new("OpenPortals Demo World")
    try:
        for o in hidden:
            o.hide_render = True
        scene.collection.objects.link(cam)
        scene.collection.objects.link(sun)
        sun_data.energy = 3.0
        sun.rotation_euler = (0.5, 0.3, 0.8)
        cx, cy = (lo[:2] + hi[:2]) / 2
        cam_data.type = "ORTHO"
        w, h = size
        cam_data.ortho_scale = float(max(hi[0] - lo[0], (hi[1] - lo[1]) * w / h)) * 1.05
        top = hi[2] + g.voxel_size
        cam.location = (cx, cy, top)
        cam.rotation_euler = (0.0, 0.0, 0.0)
        cam_data.clip_start = top - cut_height(extraction)  # cut away the ceiling
        cam_data.clip_end = float(hi[2] - lo[2]) + 4 * g.voxel_size
        scene.camera = cam
        r.engine = engine
        if engine == "CYCLES":
            scene.cycles.device = "CPU"
            scene.cycles.samples = samples
            scene.cycles.use_denoising = False
            scene.cycles.use_adaptive_sampling = False
        r.resolution_x, r.resolution_y, r.resolution_percentage = w, h, 100
        r.image_settings.file_format = "PNG"
        r.filepath = os.path.abspath(path)
        bpy.ops.render.render(write_still=True, scene=scene.name)
    finally:
        for o in hidden:
            o.hide_render = False
        bpy.data.objects.remove(cam)
        bpy.data.cameras.remove(cam_data)
        bpy.data.objects.remove(sun)
        bpy.data.lights.remove(sun_data)
        if tmp_world is not None:
            bpy.data.worlds.remove(tmp_world)
        r.engine, r.resolution_x, r.resolution_y = saved["engine"], saved["x"], saved["y"]
        r.resolution_percentage, r.filepath, scene.camera = saved["pct"], saved["path"], saved["camera"]
        r.image_settings.file_format = saved["fmt"]
    return path
