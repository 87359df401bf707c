"""Undo and reload of an extraction in the interactive Blender 4.3 under Xvfb (gui_smoke.py's
``undo`` and ``reload`` modes).

- undo: Extract Portals as the button runs it (modal), then Ctrl+Z through Blender's event
  simulation: every datablock of every kind is as before; Ctrl+Shift+Z: the results are back.
- reload: extract, save the .blend, reopen it: the region overlay (its attribute and material),
  the portal objects and the statistics the panel shows are intact, the panel draws without a
  Python error, the ray bundle runs; a rerun after reopening replaces the results cleanly.
"""
from __future__ import annotations

import json

from .conftest import HERE, MODULE

XVFB = ("xvfb-run", "-a", "-s", "-screen 0 1280x800x24 +extension GLX")


def _gui(blender_root, installed_user, blend, out, mode, *flags):
    proc = blender_root.run(*XVFB, "blender", blend, *flags, "--python", HERE / "gui_smoke.py", "--", out,
                            user_resources=installed_user, timeout=240, check=False, OPENPORTALS_MODULE=MODULE,
                            OPENPORTALS_GUI_MODE=mode, OPENPORTALS_GUI_RESOLUTION="48")
    path = out / "gui_report.json"
    assert path.is_file(), f"no report (exit {proc.returncode})\n{proc.stdout[-6000:]}\n{proc.stderr[-6000:]}"
    report = json.loads(path.read_text())
    log = proc.stdout[-4000:] + proc.stderr[-4000:]
    assert report["ok"], json.dumps({k: v for k, v in report.items() if k in ("steps", "error")}, indent=1) + log
    assert "Traceback" not in proc.stdout + proc.stderr, log  # e.g. a panel's draw failing
    return report


def _names(snap, *kinds):
    return {k: snap[k] for k in kinds}


def test_gui_undo_and_redo_an_extraction(blender_root, installed_user, two_rooms_blend, tmp_path):
    r = _gui(blender_root, installed_user, two_rooms_blend, tmp_path / "undo", "undo", "--enable-event-simulate")
    before, extracted = r["before"], r["extracted"]
    assert "OpenPortals" in extracted["collections"] and "OpenPortals" not in before["collections"]
    assert r["undone"] == before  # every datablock of every kind, and the (empty) statistics
    assert r["redone"] == extracted
    print("undo", r["steps"])


def test_gui_save_reopen_ray_bundle_and_rerun(blender_root, installed_user, two_rooms_blend, tmp_path):
    r = _gui(blender_root, installed_user, two_rooms_blend, tmp_path / "reload", "reload")
    kinds = ("objects", "meshes", "materials", "collections", "stats")
    assert _names(r["reopened"], *kinds) == _names(r["extracted"], *kinds)
    before, after = r["checks_before"], r["checks_after"]
    assert after == before, (before, after)
    assert after["overlay_has_region"] and after["overlay_colour_node"] and after["portal_props"]
    assert after["portal_objects"] == after["stats_portals"] >= 1 and after["stats_regions"] >= 2
    assert r["ray_bundle"] == ["FINISHED"] and r["ray_stats"]["rays"] > 0
    assert "OpenPortals Rays" in r["rerun"]["objects"] or "OpenPortals Rays" not in r["reopened"]["objects"]
    rerun = r["rerun"]
    for kind in ("objects", "meshes", "collections", "materials"):  # replaced, not duplicated (no "Portal 1-2.001")
        new = set(rerun[kind]) - set(r["extracted"][kind])
        assert not [n for n in new if not n.startswith("OpenPortals Rays")], (kind, sorted(new))
        assert set(r["extracted"][kind]) <= set(rerun[kind]), kind
    assert r["checks_rerun"] == after  # the same settings on the same scene: the same results
    print("reload", r["steps"])
