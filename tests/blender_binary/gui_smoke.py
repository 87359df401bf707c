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
# OPENPORTALS_GUI_MODE=undo (with --enable-event-simulate): extract, Ctrl+Z, Ctrl+Shift+Z;
# =reload: extract, save, reopen, check, ray bundle, rerun (see the scripts at the end).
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


def set_hidden(hidden):
    """Hide (or show again) the ceiling-like objects of OPENPORTALS_GUI_HIDE in the viewport.

    The add-on reads the visible meshes: a ceiling hidden while it extracts is no ceiling, and
    the rooms open to the sky join the outside. So the view hides it, the extraction does not.
    """
    for ob in bpy.context.scene.objects:
        if ob.name in HIDE:
            ob.hide_set(hidden)


def frame_scene(area):
    """Look at the meshes from above at an angle, with the ceiling-like objects hidden."""
    import math

    from mathutils import Euler, Vector

    set_hidden(True)
    pts = [ob.matrix_world @ Vector(c) for ob in bpy.context.scene.objects
           if ob.type == "MESH" and ob.visible_get() for c in ob.bound_box]
    if not pts:
        return
    lo = Vector([min(p[i] for p in pts) for i in range(3)])
    hi = Vector([max(p[i] for p in pts) for i in range(3)])
    r3d = area.spaces.active.region_3d
    r3d.view_perspective = "PERSP"
    if os.environ.get("OPENPORTALS_GUI_VIEW") == "inside":
        # from inside, near the -x end at two fifths of the height, along +x to the middle: the
        # first room's walls and, through the door, the next room's
        size = hi - lo
        eye = Vector((lo.x + 0.12 * size.x, (lo.y + hi.y) / 2, lo.z + 0.4 * size.z))
        target = Vector(((lo.x + hi.x) / 2, eye.y, eye.z))
        r3d.view_rotation = Euler((math.radians(90), 0, math.radians(-90))).to_quaternion()
        r3d.view_location = target
        r3d.view_distance = (target - eye).length
        return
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
            if MODE != "cancel":  # the viewport before: the grey scene, for the colour check
                report["grab_before"] = grab(os.path.join(OUT, "before.png"))
                report["shading"] = [area.spaces.active.shading.type, area.spaces.active.shading.color_type]
            if MODE != "cancel":  # hidden for the view only: the extraction takes the closed rooms
                set_hidden(False)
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
            set_hidden(True)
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


# --- OPENPORTALS_GUI_MODE=undo and =reload: sequential scripts, one generator each, driven by a
# timer (each `yield` hands control back to the event loop for that many seconds).

def _bpy_scenes():
    """tests/addon/bpy_scenes.py, loaded by path (this script runs inside Blender, not pytest)."""
    import importlib.util

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "addon", "bpy_scenes.py")
    spec = importlib.util.spec_from_file_location("openportals_bpy_scenes", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def snapshot_all():
    """Every datablock's name in every bpy.data collection (not the UI's), and the results."""
    return _bpy_scenes().snapshot_all(bpy)


def wait_for_window():
    while view3d() is None:
        yield 0.5
    log(f"window up, {len(bpy.data.objects)} objects in {bpy.data.filepath!r}")
    if MODULE not in bpy.context.preferences.addons:
        addon_utils.enable(MODULE, default_set=True, handle_error=lambda exc: log(f"enable failed: {exc!r}"))
    if MODULE not in bpy.context.preferences.addons:
        raise RuntimeError(f"add-on {MODULE} did not enable")
    view3d()[1].spaces.active.show_region_ui = True
    redraw()
    yield 1.0


def extract_and_wait(resolution):
    """Extract Portals as the panel's button runs it (INVOKE_DEFAULT, modal); wait for the end."""
    window, area, region, _ = view3d()
    bpy.context.scene.openportals.resolution = resolution
    with bpy.context.temp_override(window=window, area=area, region=region):
        result = bpy.ops.openportals.extract("INVOKE_DEFAULT")
    if "CANCELLED" in result:
        raise RuntimeError(f"extract returned {sorted(result)}")
    t0 = time.monotonic()
    while operator_running():
        redraw()
        yield 0.3
    log(f"extract at {resolution} done after {time.monotonic() - t0:.1f} s: {bpy.context.scene.openportals.stats_json[:80]}")


def key(type_, **mods):
    """A key press and release through Blender's event simulation, over the 3D viewport."""
    window, area, _, _ = view3d()
    window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=area.x + area.width // 2, y=area.y + area.height // 2)
    window.event_simulate(type=type_, value="PRESS", **mods)
    window.event_simulate(type=type_, value="RELEASE", **mods)


def undo_script():
    """Extract, Ctrl+Z: every datablock as before; Ctrl+Shift+Z: the objects are back."""
    yield from wait_for_window()
    report["before"] = snapshot_all()
    yield from extract_and_wait(RESOLUTION)
    report["extracted"] = snapshot_all()
    if report["extracted"] == report["before"]:
        raise RuntimeError("the extraction changed nothing")
    key("Z", ctrl=True)
    yield 1.5
    report["undone"] = snapshot_all()
    log(f"Ctrl+Z: {len(report['undone']['objects'])} objects (before {len(report['before']['objects'])})")
    key("Z", ctrl=True, shift=True)
    yield 1.5
    report["redone"] = snapshot_all()
    log(f"Ctrl+Shift+Z: {len(report['redone']['objects'])} objects (after extract {len(report['extracted']['objects'])})")
    finish(report["undone"] == report["before"] and report["redone"] == report["extracted"],
           None if report["undone"] == report["before"] else "undo did not restore every datablock")


def reopened_checks():
    """What a saved extraction must still have after the file is reopened."""
    p = bpy.context.scene.openportals
    st = p.stats
    overlay = bpy.data.objects["OpenPortals Regions"]
    nodes = overlay.data.materials[0].node_tree.nodes
    portals = bpy.data.collections["OpenPortals Portals"].objects
    return {"stats_regions": st.get("regions"), "stats_portals": st.get("portals"),
            "overlay_faces": len(overlay.data.polygons),
            "overlay_has_region": "region" in overlay.data.attributes,
            "overlay_colour_node": any(n.type == "ATTRIBUTE" and n.attribute_name == "region_color" for n in nodes),
            "portal_objects": len(portals),
            "portal_props": all("regions" in o and o["area"] > 0 for o in portals)}


def reload_script():
    """Extract, save, reopen: overlay, portals, panel statistics and the ray bundle still work;
    a rerun after reopening replaces the results cleanly."""
    yield from wait_for_window()
    yield from extract_and_wait(RESOLUTION)
    report["extracted"] = snapshot_all()
    report["checks_before"] = reopened_checks()
    path = os.path.join(OUT, "saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    log(f"saved {path}")
    bpy.ops.wm.open_mainfile(filepath=path)
    yield 2.0
    log(f"reopened {bpy.data.filepath!r}")
    report["reopened"] = snapshot_all()
    report["checks_after"] = reopened_checks()
    window, area, region, ui = view3d()
    area.spaces.active.show_region_ui = True
    ui.active_panel_category = TAB
    redraw()
    yield 1.5  # the panel draws the saved statistics
    report["grab"] = grab(os.path.join(OUT, "reopened.png"))
    bpy.context.scene.cursor.location = (2.0, 2.0, 1.5)  # inside the first room
    with bpy.context.temp_override(window=window, area=area, region=region):
        report["ray_bundle"] = sorted(bpy.ops.openportals.ray_bundle())
    report["ray_stats"] = bpy.context.scene.openportals.ray_stats
    log(f"ray bundle {report['ray_bundle']}: {report['ray_stats'].get('rays')} rays")
    yield from extract_and_wait(RESOLUTION)
    report["rerun"] = snapshot_all()
    report["checks_rerun"] = reopened_checks()
    finish(True)


def drive(script):
    """A timer callback that runs ``script`` (a generator of delays) to its end."""
    def tick():
        try:
            if time.monotonic() - t_start > TIMEOUT:
                finish(False, f"timed out after {TIMEOUT:.0f} s")
                return None
            return next(script)
        except StopIteration:
            return None
        except Exception:  # noqa: BLE001 - any failure ends the run with a report
            finish(False, traceback.format_exc())
            return None
    return tick


if MODE in ("undo", "reload"):
    bpy.app.timers.register(drive({"undo": undo_script, "reload": reload_script}[MODE]()), first_interval=1.0,
                            persistent=True)
else:
    bpy.app.timers.register(step, first_interval=1.0)
