"""The command line: ``blender -b scene.blend -c openportals extract --resolution 128 --out DIR``.

The same :func:`main` runs under the ``bpy`` module (``python -m openportals_addon ...``) and
:func:`extract` / :func:`demo` are the Python functions behind it. Exit code 0 on success,
1 on bad input (message on stderr), 2 on bad arguments.
"""

import argparse
import json
import os
import sys
import time

import bpy

from . import export, operators, run

EXIT_OK, EXIT_FAIL, EXIT_USAGE = 0, 1, 2


def _parser():
    p = argparse.ArgumentParser(prog="openportals", description="OpenPortals: portals in the empty space of a scene "
                                "(Noel & Biri, ISMM 2015).")
    sub = p.add_subparsers(dest="cmd", required=True)

    def common(sp):
        sp.add_argument("--blend", help="open this .blend first (default: the file Blender has loaded)")
        sp.add_argument("--scene", help="scene name (default: the active scene)")
        sp.add_argument("--resolution", type=int, help="voxels along the longest side")
        sp.add_argument("--voxel-size", type=float, help="voxel side in scene units (overrides --resolution)")
        sp.add_argument("--budget-mb", type=float, help="memory budget in MB")
        sp.add_argument("--border", choices=["empty", "solid"])
        sp.add_argument("--labeling", choices=["forest", "opening"])
        sp.add_argument("--collection", help="only the objects of this collection")
        sp.add_argument("--bounds", help="name of an object whose bounding box is the grid")
        sp.add_argument("--out", required=True, help="output directory")
        sp.add_argument("--formats", default="ply,json,gltf", help="comma separated: ply,json,gltf,usd")
        sp.add_argument("--save", metavar="BLEND", help="save the scene with the results to this .blend")

    ex = sub.add_parser("extract", help="extract portals and write the exports")
    common(ex)
    ex.add_argument("--render", metavar="PNG", help="also render the region overlays to this picture")
    de = sub.add_parser("demo", help="extract, export and render the overlays (a sample scene if no --blend)")
    common(de)
    de.add_argument("--samples", type=int, default=16, help="Cycles samples (denoising off)")
    de.add_argument("--engine", default="CYCLES", choices=["CYCLES", "BLENDER_EEVEE", "BLENDER_WORKBENCH"])
    de.add_argument("--size", default="800x500", help="picture size WxH")
    return p


def apply_settings(scene, resolution=None, voxel_size=None, budget_mb=None, border=None, labeling=None,
                   collection=None, bounds=None):
    """Write command-line style overrides into the scene's OpenPortals settings."""
    p = scene.openportals
    if resolution is not None:
        p.size_mode, p.resolution = "RESOLUTION", resolution
    if voxel_size is not None:
        p.size_mode, p.voxel_size = "VOXEL_SIZE", voxel_size
    if budget_mb is not None:
        p.memory_budget_mb = budget_mb
    if border is not None:
        p.border = border.upper()
    if labeling is not None:
        p.labeling = labeling.upper()
    if collection is not None:
        c = bpy.data.collections.get(collection)
        if c is None:
            raise run.OpenPortalsError(f"No collection named '{collection}'")
        p.source, p.collection = "COLLECTION", c
    if bounds is not None:
        o = bpy.data.objects.get(bounds)
        if o is None:
            raise run.OpenPortalsError(f"No object named '{bounds}'")
        p.bounds_object = o


def _scene(name):
    if name is None:
        return bpy.context.scene
    s = bpy.data.scenes.get(name)
    if s is None:
        raise run.OpenPortalsError(f"No scene named '{name}'")
    return s


def extract(out_dir, scene=None, formats=("ply", "json", "gltf"), render=None, save=None, **overrides):
    """Extract portals of ``scene`` (default: the active one), make the objects, write the
    exports into ``out_dir``. Returns ``(extraction, {format: path})``."""
    scene = scene or bpy.context.scene
    apply_settings(scene, **overrides)
    progress = operators._progress_printer
    ex = operators.extract_scene(bpy.context, scene, progress=progress)
    paths = export.export_all(scene, ex, out_dir, formats=tuple(formats))
    if render:
        paths["render"] = render_overlays(scene, ex, render)
    if save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(save), copy=True)
        paths["blend"] = save
    with open(os.path.join(out_dir, "stats.json"), "w") as f:
        json.dump(scene.openportals.stats, f, indent=1)
    paths["stats"] = os.path.join(out_dir, "stats.json")
    return ex, paths


def cut_height(extraction):
    """World z just below the ceiling: the bottom of the highest run of voxel layers that are
    mostly scene (a ceiling or roof); just above the top scene voxel if there is none."""
    import numpy as np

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
    from . import objects
    import numpy as np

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


def demo(out_dir, blend=None, resolution=64, engine="CYCLES", samples=16, size=(800, 500), **overrides):
    """The main job: on ``blend`` (or the built-in Ajar Door sample) extract portals, write
    the exports and a picture of the overlays into ``out_dir``; returns {name: path}."""
    if blend:
        bpy.ops.wm.open_mainfile(filepath=os.path.abspath(blend))
    else:
        from . import samples as smp
        bpy.ops.wm.read_factory_settings(use_empty=True)
        _ensure_registered()
        smp.ajar_door(bpy.context.scene)
    os.makedirs(out_dir, exist_ok=True)
    t = time.perf_counter()
    overrides.setdefault("resolution", resolution)
    ex, paths = extract(out_dir, bpy.context.scene, **overrides)
    paths["render"] = render_overlays(bpy.context.scene, ex, os.path.join(out_dir, "overlays.png"),
                                      engine=engine, samples=samples, size=size)
    print(f"OpenPortals demo: {ex.stats['regions']} regions, {ex.stats['portals']} portals, "
          f"{time.perf_counter() - t:.1f} s; wrote {out_dir}", flush=True)
    return paths


def _ensure_registered():
    if not hasattr(bpy.types.Scene, "openportals") or not hasattr(bpy.context.scene, "openportals"):
        from . import register
        register()


def main(argv=None) -> int:
    """Parse ``argv`` and run; returns the exit code (what ``-c openportals`` returns)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        a = _parser().parse_args(argv)
    except SystemExit as e:  # --help (0) or bad arguments (2)
        return int(e.code or 0)
    try:
        if a.blend and a.cmd == "extract":
            bpy.ops.wm.open_mainfile(filepath=os.path.abspath(a.blend))
        _ensure_registered()
        ov = dict(resolution=a.resolution, voxel_size=a.voxel_size, budget_mb=a.budget_mb, border=a.border,
                  labeling=a.labeling, collection=a.collection, bounds=a.bounds)
        formats = tuple(f.strip() for f in a.formats.split(",") if f.strip())
        if a.cmd == "extract":
            ex, paths = extract(a.out, _scene(a.scene), formats=formats, render=a.render, save=a.save, **ov)
        else:
            w, h = (int(x) for x in a.size.lower().split("x"))
            ov["resolution"] = a.resolution or 64
            paths = demo(a.out, blend=a.blend, engine=a.engine, samples=a.samples, size=(w, h),
                         formats=formats, save=a.save, **ov)
        for k, pth in paths.items():
            print(f"OpenPortals: {k}: {pth}")
        return EXIT_OK
    except run.OpenPortalsError as exc:
        print(f"OpenPortals: error: {exc}", file=sys.stderr, flush=True)
        return EXIT_FAIL
    except Exception as exc:  # noqa: BLE001 - a failure is an exit code, the detail on request
        print(f"OpenPortals: failed: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        if os.environ.get("OPENPORTALS_DEBUG"):
            import traceback
            traceback.print_exc()
        return EXIT_FAIL


def cli_handler(argv):
    """Handler for ``bpy.utils.register_cli_command("openportals", ...)``."""
    return main(argv)
