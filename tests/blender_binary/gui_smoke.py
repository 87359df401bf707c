"""Run inside an interactive Blender under Xvfb: drive the OpenPortals UI, grab the screen, quit.

    xvfb-run -a -s "-screen 0 1280x800x24" blender SCENE.blend --python gui_smoke.py -- OUT_DIR

Enables the add-on, opens the 3D viewport's sidebar on the OpenPortals tab, runs the extract
operator, waits until it has finished, grabs the X root window (xwd | xwdtopnm | pnmtopng) to
OUT_DIR/screenshot.png (the scene seen from above, the objects in OPENPORTALS_GUI_HIDE hidden,
default "Ceiling"), falls back to Blender's own screen.screenshot if that fails, writes
OUT_DIR/gui_report.json and quits. Everything is driven from timers, as a user's clicks would be
handled by the running event loop. Exits non-zero (via the report) on any failure; a watchdog
quits Blender if a step hangs.
"""
import json
import os
import subprocess
import sys
import time
import traceback

import addon_utils
import bpy

OUT = sys.argv[sys.argv.index("--") + 1]
MODULE = os.environ.get("OPENPORTALS_MODULE", "bl_ext.user_default.openportals")
OPERATOR = os.environ.get("OPENPORTALS_OPERATOR", "openportals.extract")
TAB = os.environ.get("OPENPORTALS_TAB", "OpenPortals")
TIMEOUT = float(os.environ.get("OPENPORTALS_GUI_TIMEOUT", "150"))
HIDE = set(filter(None, os.environ.get("OPENPORTALS_GUI_HIDE", "Ceiling").split(",")))
# OPENPORTALS_GUI_MODE=cancel (Blender started with --enable-event-simulate): run the extraction
# at OPENPORTALS_GUI_RESOLUTION, press Esc while it runs, and require the scene to be as before.
MODE = os.environ.get("OPENPORTALS_GUI_MODE", "smoke")
RESOLUTION = int(os.environ.get("OPENPORTALS_GUI_RESOLUTION", "384"))
os.makedirs(OUT, exist_ok=True)

report = {"module": MODULE, "operator": OPERATOR, "steps": [], "ok": False}
t_start = time.monotonic()


def log(msg):
    report["steps"].append(f"{time.monotonic() - t_start:6.1f}s {msg}")
    print("gui_smoke:", msg, flush=True)


def finish(ok, error=None):
    report["ok"] = ok
    if error:
        report["error"] = error
        log("ERROR " + error)
    with open(os.path.join(OUT, "gui_report.json"), "w") as f:
        json.dump(report, f, indent=1)
    bpy.ops.wm.quit_blender()


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                regions = {r.type: r for r in area.regions}
                return window, area, regions["WINDOW"], regions["UI"]
    return None


def redraw():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            area.tag_redraw()


def grab(path):
    """X root-window grab; Blender's own screenshot if the X tools fail."""
    display = os.environ.get("DISPLAY", "")
    try:
        xwd = subprocess.run(["xwd", "-root", "-silent", "-display", display], capture_output=True, check=True, timeout=30)
        pnm = subprocess.run(["xwdtopnm"], input=xwd.stdout, capture_output=True, check=True, timeout=30)
        png = subprocess.run(["pnmtopng"], input=pnm.stdout, capture_output=True, check=True, timeout=30)
        with open(path, "wb") as f:
            f.write(png.stdout)
        return "xwd -root"
    except Exception as exc:  # noqa: BLE001 - report and fall back
        log(f"xwd grab failed ({exc!r}); using bpy.ops.screen.screenshot")
        window, area, region, _ = view3d()
        with bpy.context.temp_override(window=window):
            bpy.ops.screen.screenshot(filepath=path)
        return "bpy.ops.screen.screenshot"


state = {"step": 0, "t": time.monotonic(), "operator_started": None, "esc": None}


def snapshot():
    """The names of every object, mesh, collection and material: what a cancelled run must keep."""
    return {"objects": sorted(o.name for o in bpy.data.objects),
            "meshes": sorted(m.name for m in bpy.data.meshes),
            "collections": sorted(c.name for c in bpy.data.collections),
            "materials": sorted(m.name for m in bpy.data.materials)}


def operator_running():
    """Is the extract operator still running modally in some window?"""
    for window in bpy.context.window_manager.windows:
        for op in getattr(window, "modal_operators", ()):
            if op.bl_idname.lower().replace("_ot_", ".") == OPERATOR:
                return True
    return False


def frame_scene(area):
    """Look at the meshes from above at an angle, with the ceiling-like objects hidden."""
    import math

    from mathutils import Euler, Vector

    for ob in bpy.context.scene.objects:
        if ob.name in HIDE:
            ob.hide_set(True)
    pts = [ob.matrix_world @ Vector(c) for ob in bpy.context.scene.objects
           if ob.type == "MESH" and ob.visible_get() for c in ob.bound_box]
    if not pts:
        return
    lo = Vector([min(p[i] for p in pts) for i in range(3)])
    hi = Vector([max(p[i] for p in pts) for i in range(3)])
    r3d = area.spaces.active.region_3d
    r3d.view_perspective = "PERSP"
    r3d.view_rotation = Euler((math.radians(45), 0, math.radians(20))).to_quaternion()
    # Centre a little to the right so the scene sits left of the open sidebar.
    right = r3d.view_rotation @ Vector((1.0, 0.0, 0.0))
    r3d.view_location = (lo + hi) / 2 + right * (hi - lo).length * 0.18
    r3d.view_distance = (hi - lo).length * 1.35


def step():
    try:
        s = state["step"]
        if time.monotonic() - t_start > TIMEOUT:
            finish(False, f"timed out at step {s} after {TIMEOUT:.0f} s")
            return None
        if s == 0:  # the window exists and has drawn once
            if view3d() is None:
                return 0.5
            log(f"window up, {len(bpy.data.objects)} objects in {bpy.data.filepath!r}")
            log(f"GPU backend {bpy.context.preferences.system.gpu_backend}; "
                f"renderer {__import__('gpu').platform.renderer_get()}")
            addon_utils.enable(MODULE, default_set=True, handle_error=lambda exc: log(f"enable failed: {exc!r}"))
            if MODULE not in bpy.context.preferences.addons:
                finish(False, f"add-on {MODULE} did not enable")
                return None
            log(f"enabled {MODULE}")
            window, area, region, ui = view3d()
            area.spaces.active.show_region_ui = True
            frame_scene(area)
            redraw()
            state["step"] = 1
            return 1.0
        if s == 1:  # sidebar open: choose the OpenPortals tab (categories exist only after a draw)
            window, area, region, ui = view3d()
            try:
                ui.active_panel_category = TAB
            except TypeError as exc:
                log(f"tab {TAB!r} not available yet ({exc})")
                redraw()
                return 0.5
            log(f"sidebar on tab {ui.active_panel_category!r}")
            state["step"] = 2
            redraw()
            return 0.5
        if s == 2:  # run the operator the way the panel's button would
            window, area, region, ui = view3d()
            if MODE == "cancel":
                bpy.context.scene.openportals.resolution = RESOLUTION
                report["before"] = snapshot()
            report["objects_before"] = len(bpy.data.objects)
            module, name = OPERATOR.split(".")
            op = getattr(getattr(bpy.ops, module), name)
            with bpy.context.temp_override(window=window, area=area, region=region):
                result = op("INVOKE_DEFAULT")
            log(f"{OPERATOR} returned {sorted(result)}")
            report["operator_result"] = sorted(result)
            if "CANCELLED" in result:
                finish(False, f"{OPERATOR} was cancelled")
                return None
            state["step"] = 3
            state["operator_started"] = time.monotonic()
            return 0.3 if MODE == "cancel" else 0.5
        if s == 3 and MODE == "cancel":  # press Esc while it runs; it must stop and leave nothing
            if state["esc"] is None:
                if not operator_running():
                    finish(False, "the extraction finished before Esc could be pressed")
                    return None
                window = view3d()[0]
                window.event_simulate(type="ESC", value="PRESS")
                window.event_simulate(type="ESC", value="RELEASE")
                state["esc"] = time.monotonic()
                report["esc_after_s"] = round(state["esc"] - state["operator_started"], 2)
                log(f"Esc pressed {report['esc_after_s']} s after the start")
                return 0.2
            if operator_running():
                if time.monotonic() - state["esc"] > 60:
                    finish(False, "still running 60 s after Esc")
                    return None
                return 0.2
            report["stopped_after_s"] = round(time.monotonic() - state["esc"], 2)
            report["after"] = snapshot()
            log(f"stopped {report['stopped_after_s']} s after Esc")
            same = report["after"] == report["before"]
            finish(same, None if same else "the scene changed")
            return None
        if s == 3:  # wait for it: a modal operator has finished when it leaves the windows' handlers
            if operator_running():
                redraw()
                return 0.5
            log(f"{OPERATOR} done after {time.monotonic() - state['operator_started']:.1f} s")
            report["objects_after"] = len(bpy.data.objects)
            log(f"objects: {report['objects_before']} before, {report['objects_after']} after")
            redraw()
            state["step"] = 4
            return 2.0  # let the panel show the result
        if s == 4:
            path = os.path.join(OUT, "screenshot.png")
            report["grab"] = grab(path)
            log(f"screenshot via {report['grab']} -> {path}")
            finish(True)
            return None
    except Exception:  # noqa: BLE001 - any failure ends the run with a report
        finish(False, traceback.format_exc())
        return None


bpy.app.timers.register(step, first_interval=1.0)
