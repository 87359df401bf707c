"""Run inside an interactive Blender under Xvfb started with --enable-event-simulate: start
Extract Portals from the UI, press Esc while it runs, and check that the scene is as it was.

    xvfb-run -a blender SCENE.blend --enable-event-simulate --python gui_cancel.py -- OUT_DIR

Writes OUT_DIR/cancel_report.json and quits. Driven from timers, like gui_smoke.py.
"""
import json
import os
import sys
import time
import traceback

import addon_utils
import bpy

OUT = sys.argv[sys.argv.index("--") + 1]
MODULE = os.environ.get("OPENPORTALS_MODULE", "bl_ext.user_default.openportals")
RESOLUTION = int(os.environ.get("OPENPORTALS_GUI_RESOLUTION", "384"))
os.makedirs(OUT, exist_ok=True)
report = {"steps": [], "ok": False}
t0 = time.monotonic()
state = {"step": 0}


def log(msg):
    report["steps"].append(f"{time.monotonic() - t0:6.1f}s {msg}")
    print("gui_cancel:", msg, flush=True)


def finish(ok, error=None):
    report["ok"] = ok
    if error:
        report["error"] = error
        log("ERROR " + error)
    with open(os.path.join(OUT, "cancel_report.json"), "w") as f:
        json.dump(report, f, indent=1)
    bpy.ops.wm.quit_blender()


def view3d():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                return window, area, {r.type: r for r in area.regions}["WINDOW"]
    return None


def running():
    return any(op.bl_idname == "OPENPORTALS_OT_extract"
               for w in bpy.context.window_manager.windows for op in w.modal_operators)


def snapshot():
    return {"objects": sorted(o.name for o in bpy.data.objects),
            "meshes": sorted(m.name for m in bpy.data.meshes),
            "collections": sorted(c.name for c in bpy.data.collections),
            "materials": sorted(m.name for m in bpy.data.materials)}


def step():
    try:
        s = state["step"]
        if time.monotonic() - t0 > 150:
            finish(False, f"timed out at step {s}")
            return None
        if s == 0:
            if view3d() is None:
                return 0.5
            addon_utils.enable(MODULE, default_set=True)
            bpy.context.scene.openportals.resolution = RESOLUTION
            report["before"] = snapshot()
            window, area, region = view3d()
            with bpy.context.temp_override(window=window, area=area, region=region):
                result = bpy.ops.openportals.extract("INVOKE_DEFAULT")
            log(f"extract at resolution {RESOLUTION} returned {sorted(result)}")
            state["step"], state["t"] = 1, time.monotonic()
            return 0.3
        if s == 1:  # press Esc while it runs
            if not running():
                finish(False, "the extraction finished before Esc could be pressed")
                return None
            window = view3d()[0]
            window.event_simulate(type="ESC", value="PRESS")
            window.event_simulate(type="ESC", value="RELEASE")
            report["esc_after_s"] = round(time.monotonic() - state["t"], 2)
            log(f"Esc pressed {report['esc_after_s']} s after the start")
            state["step"], state["t"] = 2, time.monotonic()
            return 0.2
        if s == 2:  # it must stop and leave nothing behind
            if running():
                if time.monotonic() - state["t"] > 60:
                    finish(False, "still running 60 s after Esc")
                    return None
                return 0.2
            report["stopped_after_s"] = round(time.monotonic() - state["t"], 2)
            report["after"] = snapshot()
            log(f"stopped {report['stopped_after_s']} s after Esc")
            finish(report["after"] == report["before"],
                   None if report["after"] == report["before"] else "the scene changed")
            return None
    except Exception:  # noqa: BLE001 - any failure ends the run with a report
        finish(False, traceback.format_exc())
        return None


bpy.app.timers.register(step, first_interval=1.0)
