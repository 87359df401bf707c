"""Operators: Extract Portals (modal with progress and ESC, or synchronous from scripts),
Launch Ray Bundle, Export. Thin: gather from Blender, call :mod:`.run`, make data with
:mod:`.objects`."""

import json
import time

import bpy
import numpy as np
from bpy.props import BoolProperty, StringProperty

from . import objects, rays, run, scene as scene_mod

# The last extraction per scene, for the ray bundle (session memory, never saved).
_CACHE = {}


def _progress_printer(stage, frac):
    print(f"OpenPortals: {frac * 100:3.0f}% {stage}", flush=True)


def prepare(context, scene=None):
    """Main-thread part before the computation: settings, triangles, bounds."""
    scene = scene or context.scene
    props = scene.openportals
    settings = props.to_settings()
    v, t, info = scene_mod.gather(context, scene, settings=props)
    bounds = scene_mod.bounds_of(props)
    info["seeds"] = scene_mod.seeds_of(scene, props, scene.view_layers[0] if context is None else context.view_layer)
    return settings, v, t, bounds, info


def _key(settings, v, t, bounds, info):
    seeds = info.get("seeds")
    return scene_mod.fingerprint(v, t, (settings, bounds and tuple(map(tuple, bounds)),
                                        None if seeds is None else seeds.tolist()))


def finish(scene, extraction, info, key):
    """Main-thread part after the computation: all Blender data at once."""
    stats = dict(extraction.stats)
    stats["objects"] = len(info["objects"])
    t = time.perf_counter()
    objects.build(scene, extraction)
    stats["seconds"]["blender_data"] = round(time.perf_counter() - t, 4)
    scene.openportals.stats_json = json.dumps(stats)
    scene.openportals.ray_stats_json = ""
    _CACHE[scene.name] = (key, extraction)
    return stats


def extract_scene(context, scene=None, progress=None):
    """Run a whole extraction synchronously on ``scene`` and make its objects; returns the
    :class:`run.Extraction`. Raises :class:`run.OpenPortalsError` on bad input."""
    scene = scene or context.scene
    settings, v, t, bounds, info = prepare(context, scene)
    ex = run.extract(v, t, settings, bounds, progress=progress, seeds=info["seeds"])
    finish(scene, ex, info, _key(settings, v, t, bounds, info))
    return ex


def _summary(stats):
    s = stats["shape"]
    return (f"OpenPortals: {stats['regions']} regions, {stats['portals']} portals on a "
            f"{s[0]}x{s[1]}x{s[2]} grid in {stats['seconds']['total']:.2f} s")


class OPENPORTALS_OT_extract(bpy.types.Operator):
    """Voxelize the scene, find its regions and portals, and show them in the OpenPortals collection"""

    bl_idname = "openportals.extract"
    bl_label = "Extract Portals"
    bl_options = {"REGISTER", "UNDO"}

    _timer = None
    _job = None

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def execute(self, context):
        progress = _progress_printer if bpy.app.background else None
        try:
            ex = extract_scene(context, progress=progress)
        except run.OpenPortalsError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        except Exception as exc:  # never a traceback in the user's face; the console has the detail
            self.report({"ERROR"}, f"OpenPortals failed: {type(exc).__name__}: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, _summary(ex.stats))
        return {"FINISHED"}

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        if context.window_manager.openportals_stage:
            self.report({"WARNING"}, "OpenPortals: an extraction is already running (Esc cancels it)")
            return {"CANCELLED"}
        try:
            settings, v, t, bounds, info = prepare(context)
        except run.OpenPortalsError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self._info = info
        self._key = _key(settings, v, t, bounds, info)
        self._job = run.Job(v, t, settings, bounds, info["seeds"])
        wm = context.window_manager
        wm.openportals_stage = "start"
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        wm.openportals_progress = 0.0
        wm.openportals_stage = ""
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        self._redraw(context)

    @staticmethod
    def _redraw(context):
        for area in (context.screen.areas if context.screen is not None else ()):
            if area.type == "VIEW_3D":
                area.tag_redraw()

    def modal(self, context, event):
        job = self._job
        if event.type == "ESC":
            job.cancel()
            self._end(context)
            self.report({"WARNING"}, "OpenPortals: cancelled, scene unchanged")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        wm = context.window_manager
        pct = 100.0 * job.fraction
        wm.progress_update(int(pct))
        wm.openportals_progress = pct
        wm.openportals_stage = job.stage
        if context.workspace is not None:
            context.workspace.status_text_set(f"OpenPortals: {job.stage} ({pct:.0f}%), Esc to cancel")
        self._redraw(context)
        if not job.done:
            return {"RUNNING_MODAL"}
        self._end(context)
        if job.error is not None:
            exc = job.error
            msg = str(exc) if isinstance(exc, run.OpenPortalsError) else f"OpenPortals failed: {type(exc).__name__}: {exc}"
            self.report({"ERROR"}, msg)
            return {"CANCELLED"}
        try:
            stats = finish(context.scene, job.result, self._info, self._key)
        except Exception as exc:
            self.report({"ERROR"}, f"OpenPortals failed making objects: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, _summary(stats))
        return {"FINISHED"}


def _bvh_tracer(v, t):
    """Blender's own BVH tree: the fallback where no embreex wheel exists."""
    from mathutils import Vector
    from mathutils.bvhtree import BVHTree

    class _T:
        name = "mathutils BVHTree"

        def __init__(self):
            self.tree = BVHTree.FromPolygons([tuple(p) for p in v], [tuple(f) for f in t])

        def first_hit(self, origins, directions):
            out = np.full(len(origins), np.inf)
            for i, (o, d) in enumerate(zip(origins, directions)):
                hit = self.tree.ray_cast(Vector(o), Vector(d))
                if hit[0] is not None:
                    out[i] = hit[3]
            return out

    return _T()


def ray_origin(context, props):
    """World origin and Z axis (the hemisphere's normal) of the ray bundle."""
    if props.ray_origin == "CURSOR":
        m = context.scene.cursor.matrix
    else:
        ob = context.active_object
        if ob is None:
            raise run.OpenPortalsError("Origin is Active Object but no object is active")
        m = ob.matrix_world
    m = np.array(m, np.float64)
    return m[:3, 3].copy(), m[:3, 2] / max(np.linalg.norm(m[:3, 2]), 1e-12)


def get_extraction(context, scene):
    """The scene's current extraction: the cached one if the geometry and settings did not
    change, else a fresh one computed without touching the scene."""
    settings, v, t, bounds, info = prepare(context, scene)
    key = _key(settings, v, t, bounds, info)
    cached = _CACHE.get(scene.name)
    if cached is not None and cached[0] == key:
        return cached[1], v, t
    ex = run.extract(v, t, settings, bounds, seeds=info["seeds"])
    _CACHE[scene.name] = (key, ex)
    return ex, v, t


def launch_ray_bundle(context, scene=None):
    """Trace the ray bundle of the scene's settings and make the rays object; returns stats."""
    scene = scene or context.scene
    props = scene.openportals
    ex, v, t = get_extraction(context, scene)
    origin, normal = ray_origin(context, props)
    o, d = rays.sample(ex, origin, int(props.ray_count), props.ray_strategy.lower(), int(props.ray_seed), normal)
    v2, t2 = run.clean_triangles(v, t)
    tracer = rays.make_tracer(v2, t2, fallback=_bvh_tracer)
    hit = tracer.first_hit(o, d)
    outcome, neigh, length = rays.classify(ex, o, d, hit)
    stats = rays.bundle_stats(outcome, neigh, rays.region_at(ex, origin), props.ray_strategy.lower(), tracer.name)
    radius = props.ray_radius or ex.grid.voxel_size * 0.08
    objects.build_rays(scene, o, d, length, outcome, radius)
    props.ray_stats_json = json.dumps(stats)
    return stats


class OPENPORTALS_OT_ray_bundle(bpy.types.Operator):
    """Trace a bundle of rays from the origin and colour them by where they go first"""

    bl_idname = "openportals.ray_bundle"
    bl_label = "Launch Ray Bundle"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            s = launch_ray_bundle(context)
        except run.OpenPortalsError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        except Exception as exc:
            self.report({"ERROR"}, f"OpenPortals ray bundle failed: {type(exc).__name__}: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, f"OpenPortals: {s['rays']} rays, {100 * s['fraction_left']:.0f}% leave region "
                              f"{s['origin_region']}, {s['hit_first']} hit geometry first")
        return {"FINISHED"}


class OPENPORTALS_OT_export(bpy.types.Operator):
    """Export the portals (PLY, glTF, optionally USD) and the region graph (JSON)"""

    bl_idname = "openportals.export"
    bl_label = "Export Portals"
    bl_options = {"REGISTER"}

    directory: StringProperty(subtype="DIR_PATH")
    usd: BoolProperty(name="USD", default=False)

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        from . import export
        try:
            ex, _, _ = get_extraction(context, context.scene)
            paths = export.export_all(context.scene, ex, bpy.path.abspath(self.directory),
                                      formats=("ply", "json", "gltf") + (("usd",) if self.usd else ()))
        except run.OpenPortalsError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        except Exception as exc:
            self.report({"ERROR"}, f"OpenPortals export failed: {type(exc).__name__}: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, "OpenPortals: wrote " + ", ".join(paths.values()))
        return {"FINISHED"}


classes = (OPENPORTALS_OT_extract, OPENPORTALS_OT_ray_bundle, OPENPORTALS_OT_export)


def register():
    for c in classes:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
    _CACHE.clear()
