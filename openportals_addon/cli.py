"""The command line: ``blender -b scene.blend -c openportals extract --resolution 128 --out DIR``,
and ``blender -b in.blend -c openportals light-portals --out out.blend``.

The same :func:`main` runs under the ``bpy`` module (``python -m tools.openportals ...``), and
:func:`extract` / :func:`demo` are the Python functions behind it. Everything the arguments say
is checked before any work starts. Exit codes: 0 success; 1 the scene could not be used (Blender
could not open the file, no mesh, over the memory budget: a message on stderr, nothing written);
2 bad arguments (unknown, out of range, an output folder that cannot be written).
"""

import argparse
import json
import os
import sys
import time

import bpy

from .. import core
from ..core.options import OPTIONS
from . import export, light_portals, operators, render, sample_scene, sun

EXIT_OK, EXIT_FAIL, EXIT_USAGE = 0, 1, 2


class UsageError(ValueError):
    """An argument is wrong: exit code 2."""


def _parser():
    p = argparse.ArgumentParser(prog="openportals", description="OpenPortals: portals in the empty space of a scene "
                                "(Noel & Biri, ISMM 2015).")
    sub = p.add_subparsers(dest="cmd", required=True)

    def sizes(sp):
        sp.add_argument("--blend", help="open this .blend first (default: the file Blender has loaded)")
        sp.add_argument("--scene", help="scene name (default: the active scene)")
        size = sp.add_mutually_exclusive_group()
        size.add_argument("--resolution", type=int, help=OPTIONS["resolution"].cli_help())
        size.add_argument("--voxel-size", type=float, help=OPTIONS["voxel_size"].cli_help())
        size.add_argument("--narrowest-opening", type=float, metavar="WIDTH",
                          help=OPTIONS["narrowest_opening"].cli_help())
        sp.add_argument("--budget-mb", type=float, help=OPTIONS["budget_mb"].cli_help())
        sp.add_argument("--threads", type=int, metavar="N",
                        help=OPTIONS["threads"].cli_help() + "; default: the add-on's Threads preference")
        sp.add_argument("--labeling", choices=OPTIONS["labeling"].values(), help=OPTIONS["labeling"].help)
        sp.add_argument("--merge", type=float, help=f"{OPTIONS['merge'].cli_help()}; default {core.DEFAULT_MERGE}")
        sp.add_argument("--collection", help="only the objects of this collection")
        sp.add_argument("--bounds", help="name of an object whose bounding box is the grid")
        sp.add_argument("--glass", choices=["open", "wall"],
                        help="faces of see-through materials: left out, a glazed window is an opening (open), or "
                             "kept as walls (wall); default: the scene's Glass Is Open setting (on)")

    def common(sp):
        sizes(sp)
        sp.add_argument("--border", choices=OPTIONS["border"].values(), help=OPTIONS["border"].help)
        sp.add_argument("--out", required=True, help="output directory")
        sp.add_argument("--formats", default="ply,json,gltf", help="comma separated: " + ",".join(export.FORMATS))
        sp.add_argument("--save", metavar="BLEND", help="save the scene with the results to this .blend")

    ex = sub.add_parser("extract", help="extract portals and write the exports")
    common(ex)
    ex.add_argument("--render", metavar="PNG", help="also render the region overlays to this picture")
    de = sub.add_parser("demo", help="extract, export and render the overlays (a sample scene if no --blend)")
    common(de)
    de.add_argument("--samples", type=int, default=16, help="Cycles samples (denoising off)")
    de.add_argument("--engine", default="CYCLES", choices=["CYCLES", "BLENDER_EEVEE", "BLENDER_WORKBENCH"])
    de.add_argument("--size", default="800x500", help="picture size WxH")
    lp = sub.add_parser("light-portals", help="add Cycles light portals over the openings to the world and "
                        "save a copy of the scene")
    sizes(lp)
    lp.add_argument("--min-size", type=float, help="skip openings with a side shorter than this (scene units)")
    lp.add_argument("--out", required=True, metavar="BLEND", help="the .blend to write (a copy, with the portals)")
    lp.add_argument("--sun-lamp", action="store_true",
                    help="where the world's image has a sun (without this, no portal is made there: they make a "
                         "sunlit image noisier), take it into a Sun lamp aimed at it first, as Sun as a Lamp does")
    rm = sub.add_parser("render-mitsuba", help="render the scene in Mitsuba 3 with portalpath, the portal-guided path "
                        "tracer (needs Mitsuba in this Python: pip install -r requirements-render.txt)")
    sizes(rm)
    rm.add_argument("--out", required=True, metavar="IMAGE", help="the image to write: .exr (linear) or .png")
    rm.add_argument("--integrator", default="portalpath", choices=["portalpath", "path"],
                    help="portalpath (default) or Mitsuba's own path tracer, for comparison")
    rm.add_argument("--spp", type=int, default=64, help="samples per pixel (default 64)")
    rm.add_argument("--size", help="image size WxH (default: the scene's render resolution)")
    rm.add_argument("--alpha", type=float, default=0.3, help="portalpath's share of portal samples, in [0, 1)")
    rm.add_argument("--max-depth", type=int, default=8, help="longest path (default 8)")
    rm.add_argument("--seed", type=int, default=0)
    rm.add_argument("--portals", metavar="DIR", help="read the portals exported to DIR (portals.npz) instead of "
                    "extracting")
    return p


def overrides_of(a) -> dict:
    """The run's :class:`core.Settings` keywords from the arguments, checked now (before any
    work): a value out of range is a :class:`UsageError` naming the range."""
    ov = {}
    if a.resolution is not None:
        ov["resolution"] = a.resolution
    if a.voxel_size is not None:
        ov["voxel_size"] = a.voxel_size
    if a.narrowest_opening is not None:
        ov.update(narrowest_opening=a.narrowest_opening, voxel_size=None)
    if a.budget_mb is not None:
        if not a.budget_mb > 0:
            raise UsageError(f"--budget-mb must be a positive number of MB (> 0); got {a.budget_mb:g}")
        ov["max_bytes"] = int(a.budget_mb * 2**20)
    if getattr(a, "threads", None) is not None:
        if a.threads < 0:
            raise UsageError(f"--threads must be 0 (every core) or a whole number of cores; got {a.threads}")
        ov["threads"] = a.threads or None
    for key in ("border", "labeling", "merge"):
        if getattr(a, key, None) is not None:
            ov[key] = getattr(a, key)
    try:
        core.Settings(**ov)
    except ValueError as exc:
        text = str(exc).replace("voxel_size", "--voxel-size").replace("resolution must", "--resolution must")
        raise UsageError(text) from exc
    return ov


def _formats(text) -> tuple:
    formats = tuple(f.strip() for f in text.split(",") if f.strip())
    bad = sorted(set(formats) - set(export.FORMATS))
    if bad:
        raise UsageError(f"unknown format(s) {', '.join(bad)} for --formats; choose from {', '.join(export.FORMATS)}")
    return formats


def check_out_blend(path):
    """``light-portals --out``: a .blend file whose folder can be written."""
    if not path.lower().endswith(".blend"):
        raise UsageError(f"--out must name a .blend file to write; got {path!r}")
    check_out(os.path.dirname(os.path.abspath(path)))


def check_out(path):
    """The output folder exists (or can be made) and can be written, before any work starts."""
    try:
        os.makedirs(path, exist_ok=True)
        probe = os.path.join(path, ".openportals-write-test")
        with open(probe, "w"):
            pass
        os.remove(probe)
    except OSError as exc:
        raise UsageError(f"cannot write to the output folder {path!r}: {exc.strerror or exc}") from exc


def requested_blend(argv=None):
    """The .blend file given to Blender itself (``blender -b FILE.blend -c openportals ...``), or None."""
    argv = list(sys.argv if argv is None else argv)
    stops = [argv.index(s) for s in ("-c", "--command") if s in argv]
    if not stops:  # not Blender's own command line (the bpy module, a script)
        return None
    argv = argv[:min(stops)]
    files = [x for x in argv[1:] if x.lower().endswith(".blend")]
    return files[-1] if files else None


def check_opened(requested):
    """Blender falls back to its default scene when it cannot read the file it was given: refuse
    to analyse that scene instead."""
    if requested is None:
        return
    have = bpy.data.filepath
    if not have or os.path.realpath(have) != os.path.realpath(requested):
        raise ValueError(f"Blender could not open {requested!r} (missing or not a .blend file); "
                         "nothing was analysed")


def open_blend(path):
    try:
        bpy.ops.wm.open_mainfile(filepath=os.path.abspath(path))
    except RuntimeError as exc:
        raise ValueError(f"Blender could not open {path!r} (missing or not a .blend file): "
                         f"{str(exc).strip().splitlines()[-1]}") from exc


def _scene(name):
    if name is None:
        return bpy.context.scene
    s = bpy.data.scenes.get(name)
    if s is None:
        raise ValueError(f"No scene named '{name}'")
    return s


def apply_choices(scene, collection=None, bounds=None, glass=None):
    """Write the arguments that name Blender data, and ``--glass``, into the scene's settings."""
    p = scene.openportals
    if glass is not None:
        p.skip_see_through = glass == "open"
    if collection is not None:
        c = bpy.data.collections.get(collection)
        if c is None:
            raise ValueError(f"No collection named '{collection}'")
        p.source, p.collection = "COLLECTION", c
    if bounds is not None:
        o = bpy.data.objects.get(bounds)
        if o is None:
            raise ValueError(f"No object named '{bounds}'")
        p.bounds_object = o


CHOICES = ("collection", "bounds", "glass")  # the arguments that name Blender data (apply_choices)


def extract(out_dir, scene=None, formats=("ply", "json", "gltf"), render_png=None, save=None, **overrides):
    """Extract portals of ``scene`` (default: the active one), make the objects, write the
    exports into ``out_dir``. ``overrides`` are :class:`core.Settings` keywords for this run
    (the scene's panel settings are left as they are), and ``collection``, ``bounds`` and
    ``glass`` as :func:`apply_choices` takes them (written into the scene's settings).
    Returns ``(extraction, {format: path})``."""
    scene = scene or bpy.context.scene
    apply_choices(scene, **{k: overrides.pop(k) for k in CHOICES if k in overrides})
    ex = operators.extract_scene(bpy.context, scene, progress=operators.progress_printer, **overrides)
    paths = export.export_all(scene, ex, out_dir, formats=tuple(formats))
    if render_png:
        paths["render"] = render.render_overlays(scene, ex, render_png)
    if save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(save), copy=True)
        paths["blend"] = save
    stats = dict(scene.openportals.stats)
    with open(os.path.join(out_dir, "stats.json"), "w") as f:
        json.dump(stats, f, indent=1)
    paths["stats"] = os.path.join(out_dir, "stats.json")
    for k in ("skipped", "see_through", "hidden"):
        if stats.get(k):
            print(f"OpenPortals: warning: {stats[k]}", file=sys.stderr, flush=True)
    return ex, paths


def demo(out_dir, blend=None, engine="CYCLES", samples=16, size=(800, 500), **overrides):
    """The main job: on ``blend`` (or the built-in Ajar Door sample) extract portals, write the
    exports and a picture of the overlays into ``out_dir``; returns {name: path}. Without a size
    option the resolution keeps the scene's narrowest passage open, when the scene says how
    wide it is, and closed solids are filled when the scene says its parts are (the sample
    scenes say both)."""
    if blend:
        open_blend(blend)
    else:
        bpy.ops.wm.read_homefile(use_empty=True)
        sample_scene.build(bpy.context.scene, core.scenes.sample_scene("ajar_door"))
    scene = bpy.context.scene
    sized = {"resolution", "voxel_size", "narrowest_opening"} & set(overrides)
    if not sized and "openportals_narrowest_opening" in scene:
        overrides["narrowest_opening"] = float(scene["openportals_narrowest_opening"])
    overrides.setdefault("fill", bool(scene.get("openportals_fill", False)))
    t = time.perf_counter()
    ex, paths = extract(out_dir, scene, **overrides)
    paths["render"] = render.render_overlays(scene, ex, os.path.join(out_dir, "overlays.png"),
                                             engine=engine, samples=samples, size=size)
    print(f"OpenPortals demo: {ex.stats['regions']} regions, {ex.stats['portals']} portals at "
          f"{max(ex.stats['shape'])} voxels, {time.perf_counter() - t:.1f} s; wrote {out_dir}", flush=True)
    return paths


def _run(a) -> dict:
    """Check every argument, then do the work; returns {name: path}."""
    ov = overrides_of(a)
    if a.cmd == "light-portals":
        return _light_portals(a, ov)
    if a.cmd == "render-mitsuba":
        return _render_mitsuba(a, ov)
    formats = _formats(a.formats)
    if a.cmd == "demo":
        try:
            size = tuple(int(x) for x in a.size.lower().split("x"))
            assert len(size) == 2 and min(size) > 0 and a.samples > 0
        except (ValueError, AssertionError) as exc:
            raise UsageError(f"--size must be WIDTHxHEIGHT and --samples a positive number; got {a.size!r}, "
                             f"{a.samples}") from exc
    check_out(a.out)
    if a.cmd == "extract":
        _open(a)
        _, paths = extract(a.out, _scene(a.scene), formats=formats, render_png=a.render, save=a.save,
                           collection=a.collection, bounds=a.bounds, glass=a.glass, **ov)
        return paths
    return demo(a.out, blend=a.blend, engine=a.engine, samples=a.samples, size=size, formats=formats,
                save=a.save, collection=a.collection, bounds=a.bounds, glass=a.glass, **ov)


def _light_portals(a, ov) -> dict:
    if a.min_size is not None and not a.min_size >= 0:
        raise UsageError(f"--min-size must be a length >= 0; got {a.min_size:g}")
    check_out_blend(a.out)
    _open(a)
    scene = _scene(a.scene)
    apply_choices(scene, a.collection, a.bounds, a.glass)
    objs, found = light_portals.make_light_portals(bpy.context, scene, min_size=a.min_size, allow_sun=a.sun_lamp, **ov)
    world_sun = sun.world_sun(scene) if a.sun_lamp else None
    lamp = sun.sun_as_lamp(scene, world_sun) if world_sun is not None and world_sun.kind == "image" else ""
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(a.out), copy=True)
    print(f"OpenPortals: {len(objs)} light portal(s), {len(found.interior)} interior opening(s) not used"
          f"{light_portals.frame_note(found)}{lamp}")
    glass = light_portals.glass_note(scene)
    if glass:
        print(f"OpenPortals: warning{glass[1:]}", file=sys.stderr, flush=True)
    return {"blend": a.out}


def _render_mitsuba(a, ov) -> dict:
    from . import mitsuba_render
    size = None
    if a.size:
        try:
            size = tuple(int(x) for x in a.size.lower().split("x"))
            assert len(size) == 2 and min(size) > 0
        except (ValueError, AssertionError) as exc:
            raise UsageError(f"--size must be WIDTHxHEIGHT; got {a.size!r}") from exc
    if a.spp <= 0 or not 0 <= a.alpha < 1 or a.max_depth == 0 or a.max_depth < -1:
        raise UsageError(f"--spp must be positive, --alpha in [0, 1) and --max-depth -1 or positive; got "
                         f"{a.spp}, {a.alpha:g}, {a.max_depth}")
    if os.path.splitext(a.out)[1].lower() not in (".exr", ".png"):
        raise UsageError(f"--out must be an .exr or .png image; got {a.out!r}")
    check_out(os.path.dirname(os.path.abspath(a.out)))
    if a.portals and not os.path.isfile(os.path.join(a.portals, "portals.npz")):
        raise UsageError(f"--portals: no portals.npz in {a.portals!r} (write it with extract --formats json)")
    _open(a)
    scene = _scene(a.scene)
    apply_choices(scene, a.collection, a.bounds, a.glass)
    options = mitsuba_render.RenderOptions(a.integrator, a.spp, size, a.alpha, a.max_depth, a.seed,
                                           ov.pop("threads", None), a.portals)
    r = mitsuba_render.render_mitsuba(bpy.context, scene, a.out, options, **ov)
    where = f", {r['regions']} regions, {r['portals']} portals" if "portals" in r else ""
    print(f"OpenPortals: {r['integrator']} {r['spp']} spp at {r['size'][0]}x{r['size'][1]} in {r['render_s']:.1f} s "
          f"(extraction {r['extract_s']:.1f} s{where}; {r['lights']} light(s)"
          f"{', world colour' if r['world'] else ''})", flush=True)
    if r["skipped_lights"]:
        print(f"OpenPortals: warning: lights not bridged to Mitsuba (sun, spot, disc or ellipse): "
              f"{', '.join(r['skipped_lights'])}", file=sys.stderr, flush=True)
    return {"image": a.out}


def _open(a):
    if a.blend:
        open_blend(a.blend)
    else:
        check_opened(requested_blend())


def main(argv=None) -> int:
    """Parse ``argv`` and run; returns the exit code (what ``-c openportals`` returns)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        a = _parser().parse_args(argv)
    except SystemExit as e:  # --help (0) or bad arguments (2)
        return int(e.code or 0)
    try:
        for k, pth in _run(a).items():
            print(f"OpenPortals: {k}: {pth}")
        return EXIT_OK
    except UsageError as exc:
        print(f"openportals: error: {exc}", file=sys.stderr, flush=True)
        return EXIT_USAGE
    except ValueError as exc:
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
