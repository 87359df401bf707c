"""Operators: Extract Portals (modal with progress and Esc, or synchronous from scripts),
Launch Ray Bundle, Export. Thin: read Blender (:mod:`.session`), call the core, make data
(:mod:`.objects`)."""

import contextlib
import json
import time

import bpy
import numpy as np
from bpy.props import BoolProperty, StringProperty

from .. import core
from . import objects, session
from . import scene as scene_mod


class Refused(Exception):
    """Raised inside :func:`reporting` once the error is reported; the operator cancels."""


@contextlib.contextmanager
def reporting(op, what="OpenPortals"):
    """Report a failure in the info area instead of a traceback: the user's input (ValueError,
    worded by the core or the glue) as it is, anything else with its type; then cancel."""
    try:
        yield
    except ValueError as exc:
        op.report({"ERROR"}, str(exc))
        raise Refused from exc
    except Exception as exc:  # never a traceback in the user's face; the console has the detail
        op.report({"ERROR"}, f"{what} failed: {type(exc).__name__}: {exc}")
        raise Refused from exc


def progress_printer(stage, frac):
    """Print the stage and its share done, for runs without a window (the command line)."""
    print(f"OpenPortals: {frac * 100:3.0f}% {stage}", flush=True)


def finish(scene, extraction, info, key):
    """Main-thread part after the computation: all Blender data at once; returns the stats."""
    stats = dict(extraction.stats)
    stats["objects"] = len(info["objects"])
    stats["hidden"] = scene_mod.hidden_message(info.get("hidden", []))
    stats["see_through"] = scene_mod.see_through_message(info)
    t = time.perf_counter()
    objects.build(scene, extraction)
    stats["seconds"]["blender_data"] = round(time.perf_counter() - t, 4)
    scene.openportals.stats_json = json.dumps(stats)
    scene.openportals.ray_stats_json = ""
    session.remember(scene, key, extraction)
    return stats


def extract_scene(context, scene=None, progress=None, **overrides):
    """Run a whole extraction synchronously on ``scene`` and make its objects; returns the
    :class:`core.Extraction`. Raises ValueError on bad input."""
    scene = scene or context.scene
    settings, v, t, info = session.prepare(context, scene, **overrides)
    ex = core.extract(v, t, settings, progress=progress)
    finish(scene, ex, info, session.key(settings, v, t))
    return ex


def summary(stats):
    s = stats["shape"]
    sealed = f" ({stats['sealed_regions']} sealed)" if stats.get("sealed_regions") else ""
    text = (f"OpenPortals: {stats['regions']} regions{sealed}, {stats['portals']} portals on a "
            f"{s[0]}x{s[1]}x{s[2]} grid in {stats['seconds']['total']:.2f} s")
    for k in ("skipped", "see_through", "hidden"):
        text += f"; {stats[k]}" if stats.get(k) else ""
    return text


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
        progress = progress_printer if bpy.app.background else None
        try:
            with reporting(self):
                extract_scene(context, progress=progress)
        except Refused:
            return {"CANCELLED"}
        stats = context.scene.openportals.stats  # the extraction's, with what the scene left out
        self.report({"WARNING"} if stats["skipped"] or stats.get("hidden") else {"INFO"}, summary(stats))
        return {"FINISHED"}

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        if context.window_manager.openportals_stage:
            self.report({"WARNING"}, "OpenPortals: an extraction is already running (Esc cancels it)")
            return {"CANCELLED"}
        try:
            with reporting(self):
                settings, v, t, info = session.prepare(context)
        except Refused:
            return {"CANCELLED"}
        self._info, self._key = info, session.key(settings, v, t)
        self._job = core.Job(v, t, settings)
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

    def _show_progress(self, context):
        job, wm = self._job, context.window_manager
        pct = 100.0 * job.fraction
        wm.progress_update(int(pct))
        wm.openportals_progress = pct
        wm.openportals_stage = job.stage
        if context.workspace is not None:
            context.workspace.status_text_set(f"OpenPortals: {job.stage} ({pct:.0f}%), Esc to cancel")
        self._redraw(context)

    def modal(self, context, event):
        job = self._job
        if event.type == "ESC":
            job.cancel()
            self._end(context)
            self.report({"WARNING"}, "OpenPortals: cancelled, scene unchanged")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        self._show_progress(context)
        if not job.done:
            return {"RUNNING_MODAL"}
        self._end(context)
        try:
            with reporting(self):
                if job.error is not None:
                    raise job.error
                stats = finish(context.scene, job.result, self._info, self._key)
        except Refused:
            return {"CANCELLED"}
        self.report({"WARNING"} if stats["skipped"] or stats.get("hidden") else {"INFO"}, summary(stats))
        return {"FINISHED"}


def ray_origin(context, props):
    """World origin and Z axis (the hemisphere's normal) of the ray bundle."""
    if props.ray_origin == "CURSOR":
        m = context.scene.cursor.matrix
    else:
        ob = context.active_object
        if ob is None:
            raise ValueError("Origin is Active Object but no object is active")
        m = ob.matrix_world
    m = np.array(m, np.float64)
    return m[:3, 3].copy(), m[:3, 2] / max(np.linalg.norm(m[:3, 2]), 1e-12)


def launch_ray_bundle(context, scene=None):
    """Sample and trace the ray bundle of the scene's settings (:func:`core.ray_bundle`) and make
    the rays object; returns the outcome counts."""
    scene = scene or context.scene
    props = scene.openportals
    ex, v, t = session.current(context, scene)
    origin, normal = ray_origin(context, props)
    bundle = core.ray_bundle(ex.analysis, session.ray_scene(v, t), origin, int(props.ray_count),
                             strategy=props.ray_strategy.lower(), normal=normal, seed=int(props.ray_seed))
    rays, out = bundle.rays, bundle.outcomes
    radius = props.ray_radius or ex.grid.voxel_size * 0.08
    objects.build_rays(scene, rays.origins, rays.directions, out.distance, out.outcome, radius)
    props.ray_stats_json = json.dumps(bundle.stats)
    return bundle.stats


class OPENPORTALS_OT_ray_bundle(bpy.types.Operator):
    """Trace a bundle of rays from the origin and colour them by where they go first"""

    bl_idname = "openportals.ray_bundle"
    bl_label = "Launch Ray Bundle"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            with reporting(self, "OpenPortals ray bundle"):
                s = launch_ray_bundle(context)
        except Refused:
            return {"CANCELLED"}
        text = (f"OpenPortals: {s['rays']} rays, {100 * s['fraction_left']:.0f}% leave region "
                f"{s['origin_region']}, {s['hit_first']} hit geometry first")
        if s.get("shadow"):
            self.report({"WARNING"}, text + "; the origin is in a shadow: no ray can pass its region's portals")
        else:
            self.report({"INFO"}, text)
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
            with reporting(self, "OpenPortals export"):
                ex, _, _ = session.current(context, context.scene)
                paths = export.export_all(context.scene, ex, bpy.path.abspath(self.directory),
                                          formats=("ply", "json", "gltf") + (("usd",) if self.usd else ()))
        except Refused:
            return {"CANCELLED"}
        self.report({"INFO"}, "OpenPortals: wrote " + ", ".join(paths.values()))
        return {"FINISHED"}


classes = (OPENPORTALS_OT_extract, OPENPORTALS_OT_ray_bundle, OPENPORTALS_OT_export)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    session.register()


def unregister():
    session.unregister()
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
