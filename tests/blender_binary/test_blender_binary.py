"""Checks only a real Blender binary can do: Debian trixie's Blender 4.3 in a chroot (see conftest).

The add-on's contract checked here: the repo root is an extension (blender_manifest.toml, id
`openportals`) that `blender --command extension build/validate` accept; the shipping zip from
tools/build_extension.py (linux-x64, with its wheels) validates; installed with
`extension install-file -r user_default -e` it enables as bl_ext.user_default.openportals,
registers the CLI command `openportals` (`blender -b scene.blend -c openportals extract
--resolution 128 --out DIR` writes a JSON with `regions` and `portals`), and its UI is a
3D-viewport sidebar tab "OpenPortals" whose extract operator runs in the interactive GUI.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import zipfile
from pathlib import Path

import pytest

from .conftest import EXTENSION_ID, EXTENSION_SOURCE, HERE, MODULE, REPO

SAMPLES = sorted((REPO / "sample_blends").glob("*.blend"))[:2]


def test_version_is_debian_43(blender_root, clean_user):
    proc = blender_root.blender("--version", user_resources=clean_user)
    first = proc.stdout.strip().splitlines()[0]
    assert first.startswith("Blender 4.3"), proc.stdout


def test_python_expr_runs_with_numpy(blender_root, clean_user):
    expr = ("import bpy, sys, numpy; "
            "print('OPENPORTALS-EXPR', bpy.app.version_string, sys.version_info[:2], numpy.__version__, "
            "bpy.app.background)")
    proc = blender_root.blender("-b", "--factory-startup", "--python-exit-code", "1", "--python-expr", expr,
                                user_resources=clean_user)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("OPENPORTALS-EXPR"))
    assert " 4.3" in line and line.endswith("True"), line


def test_python_expr_error_fails(blender_root, clean_user):
    """The harness sees a failing script as a failure (so the other checks mean something)."""
    proc = blender_root.blender("-b", "--factory-startup", "--python-exit-code", "3", "--python-expr",
                                "raise SystemError('boom')", user_resources=clean_user, check=False)
    assert proc.returncode == 3, proc.stdout + proc.stderr


def test_manifest_validates(blender_root, clean_user):
    assert (EXTENSION_SOURCE / "blender_manifest.toml").is_file(), f"no blender_manifest.toml in {EXTENSION_SOURCE}"
    proc = blender_root.blender("-b", "--factory-startup", "--command", "extension", "validate", EXTENSION_SOURCE,
                                user_resources=clean_user)
    assert "Success" in proc.stdout, proc.stdout + proc.stderr


def test_built_zip_is_a_clean_extension(blender_root, extension_zip, clean_user):
    proc = blender_root.blender("-b", "--factory-startup", "--command", "extension", "validate", extension_zip,
                                user_resources=clean_user)
    assert "Success" in proc.stdout, proc.stdout + proc.stderr
    with zipfile.ZipFile(extension_zip) as zf:
        names = zf.namelist()
    assert "blender_manifest.toml" in names and "__init__.py" in names, names[:50]
    # Only the add-on's own files: no environments, tests, VCS or caches from the repo root.
    for bad in (".venv/", ".venv-np2/", ".git/", "tests/", "__pycache__/", ".pytest_cache/", "out/", "dist/"):
        assert not any(n.startswith(bad) or f"/{bad}" in n for n in names), (bad, [n for n in names if bad in n][:5])
    assert extension_zip.stat().st_size < 20 * 2**20, f"{extension_zip} is {extension_zip.stat().st_size} bytes"


def test_shipping_zip_validates(blender_root, shipping_zip, clean_user):
    """tools/build_extension.py's linux-x64 zip passes the real validator and carries cp313 wheels."""
    proc = blender_root.blender("-b", "--factory-startup", "--command", "extension", "validate", shipping_zip,
                                user_resources=clean_user)
    assert "Success" in proc.stdout, proc.stdout + proc.stderr
    with zipfile.ZipFile(shipping_zip) as zf:
        wheels = [n for n in zf.namelist() if n.endswith(".whl")]
    assert any("-cp313-" in w for w in wheels), wheels


def test_installs_enables_and_registers_cli(blender_root, installed_user):
    expr = ("import bpy, addon_utils; "
            f"print('OPENPORTALS-ENABLED', {MODULE!r} in bpy.context.preferences.addons)")
    proc = blender_root.blender("-b", "--python-exit-code", "1", "--python-expr", expr, user_resources=installed_user)
    assert "OPENPORTALS-ENABLED True" in proc.stdout, proc.stdout + proc.stderr
    proc = blender_root.blender("-c", "help", user_resources=installed_user)
    assert EXTENSION_ID in proc.stdout.split(), proc.stdout


def _counts(doc: dict) -> dict[str, int]:
    def n(v):
        return v if isinstance(v, int) and not isinstance(v, bool) else len(v)
    return {k: n(doc[k]) for k in ("regions", "portals")}


def _result_json(out: Path) -> tuple[Path, dict]:
    found = []
    for path in sorted(out.rglob("*.json")):
        try:
            doc = json.loads(path.read_text())
        except ValueError as exc:
            pytest.fail(f"{path} is not valid JSON: {exc}")
        if isinstance(doc, dict) and "regions" in doc and "portals" in doc:
            found.append((path, doc))
    assert found, f"no JSON with 'regions' and 'portals' in {out}: {[p.name for p in out.rglob('*')]}"
    return found[0]


@pytest.mark.parametrize("scene", ["two_rooms", *[p.name for p in SAMPLES]])
def test_cli_extract(blender_root, installed_user, two_rooms_blend, tmp_path, scene):
    blend = two_rooms_blend if scene == "two_rooms" else REPO / "sample_blends" / scene
    out = tmp_path / "out"
    proc = blender_root.blender("-b", blend, "-c", EXTENSION_ID, "extract", "--resolution", "128", "--out", out,
                                user_resources=installed_user, timeout=300)
    assert out.is_dir() and any(out.iterdir()), f"nothing written to {out}\n{proc.stdout}\n{proc.stderr}"
    for f in out.rglob("*"):
        assert not f.is_file() or f.stat().st_size > 0, f"empty output file {f}"
    path, doc = _result_json(out)
    counts = _counts(doc)
    assert counts["regions"] > 0 and counts["portals"] > 0, (path, counts)
    if scene == "two_rooms":  # two rooms joined by one door: at least two regions and a portal between
        assert counts["regions"] >= 2, (path, counts)
    print(scene, counts, f"{proc.seconds:.1f} s")


def test_cli_extract_sweeps_in_worker_processes(blender_root, installed_user, two_rooms_blend, tmp_path):
    """Debian's Blender (its sys.executable is the system's python3.13) starts the analysis'
    worker process for a grid of more than 2**23 voxels, and the result is the one-thread one."""
    if os.cpu_count() < 2:
        pytest.skip("one core: no worker process")
    if os.path.isdir("/dev/shm") and shutil.disk_usage("/dev/shm").free < 2**30:
        pytest.skip("less than 1 GB free in /dev/shm: the analysis keeps to threads there")
    stats = {}
    for threads in (1, 2):
        out = tmp_path / f"out{threads}"
        proc = blender_root.blender("-b", two_rooms_blend, "-c", EXTENSION_ID, "extract", "--resolution", "360",
                                    "--threads", str(threads), "--out", out, user_resources=installed_user,
                                    timeout=300)
        path = out / "stats.json"
        assert path.is_file(), f"no stats.json\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
        stats[threads] = json.loads(path.read_text())
    assert stats[1]["processes"] == 0 and stats[2]["processes"] == 1, (stats[1]["processes"], stats[2]["processes"])
    assert math.prod(stats[2]["shape"]) >= 2**23 and stats[2]["threads"] == 2
    for key in ("regions", "portals", "paper_regions", "reassigned_voxels", "shape"):
        assert stats[1][key] == stats[2][key], key
    print("workers", stats[2]["shape"], stats[2]["seconds"]["analyze"], stats[1]["seconds"]["analyze"])


def _png_stats(blender_root, png: Path, user) -> dict:
    """Size and colour statistics of a PNG, read by the real Blender (no imaging library needed)."""
    expr = ("import bpy, json, numpy as np; "
            f"im = bpy.data.images.load({str(png)!r}); w, h = im.size; "
            "px = np.empty(w * h * 4, np.float32); im.pixels.foreach_get(px); "
            "rgb = (px.reshape(-1, 4)[:, :3] * 255 + 0.5).astype(np.int32); "
            "key = rgb[:, 0] << 16 | rgb[:, 1] << 8 | rgb[:, 2]; "
            "mx = rgb.max(1); mn = rgb.min(1); sat = (mx - mn) / np.maximum(mx, 1); "
            "r, g, b = rgb.T; d = np.maximum(mx - mn, 1); "
            "hue = np.where(mx == r, (g - b) / d % 6, np.where(mx == g, (b - r) / d + 2, (r - g) / d + 4)) * 60; "
            "vivid = (sat > 0.35) & (mx > 60); "
            "bins = np.bincount((hue[vivid] // 30).astype(int) % 12, minlength=12); "
            "print('PNGSTATS' + json.dumps(dict(w=w, h=h, colours=int(np.unique(key).size), "
            "std=float(rgb.std()), mean=float(rgb.mean()), vivid=int(vivid.sum()), hues=bins.tolist())))")
    proc = blender_root.blender("-b", "--factory-startup", "--python-exit-code", "1", "--python-expr", expr,
                                user_resources=user)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("PNGSTATS"))
    return json.loads(line[len("PNGSTATS"):])


def test_gui_under_xvfb(blender_root, installed_user, two_rooms_blend, tmp_path):
    """Interactive Blender under Xvfb (Mesa llvmpipe): sidebar tab, extract operator, screenshot."""
    out = tmp_path / "gui"
    proc = blender_root.run(
        "xvfb-run", "-a", "-s", "-screen 0 1280x800x24 +extension GLX", "blender", two_rooms_blend,
        "--python", HERE / "gui_smoke.py", "--", out,
        user_resources=installed_user, timeout=240, check=False, OPENPORTALS_MODULE=MODULE,
        OPENPORTALS_GUI_VIEW="inside")  # from inside the first room: its walls and the next room's
    report_path = out / "gui_report.json"
    assert report_path.is_file(), f"no report (exit {proc.returncode})\n{proc.stdout[-6000:]}\n{proc.stderr[-6000:]}"
    report = json.loads(report_path.read_text())
    assert report["ok"], json.dumps(report, indent=1) + "\n" + proc.stdout[-4000:] + proc.stderr[-4000:]
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert report["objects_after"] > report["objects_before"], f"the extract operator made no objects: {report}"
    png = out / "screenshot.png"
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    stats = _png_stats(blender_root, png, installed_user)
    assert (stats["w"], stats["h"]) == (1280, 800) or report["grab"] != "xwd -root", stats
    assert stats["colours"] >= 64 and stats["std"] > 10, f"screenshot looks blank: {stats}"
    # Blender's default Solid viewport (Material colour) shows the regions: after the extraction
    # the walls carry vivid pixels of several hues that the grey scene before did not have
    assert report["shading"] == ["SOLID", "MATERIAL"], report["shading"]
    before = _png_stats(blender_root, out / "before.png", installed_user)
    new = [a - b for a, b in zip(stats["hues"], before["hues"])]
    assert stats["vivid"] > before["vivid"] + 5000, (before, stats)
    assert sum(n > 500 for n in new) >= 2, f"the overlay shows fewer than two hues in Solid mode: {new}"
    # docs/addon.md's picture (docs/screenshot_gui.png): refreshed on request, so a test run leaves the work tree clean.
    keep = REPO / "out" / "screenshot_gui.png"
    keep.parent.mkdir(exist_ok=True)
    shutil.copyfile(png, keep)
    if os.environ.get("OPENPORTALS_UPDATE_SCREENSHOT") == "1":
        shutil.copyfile(png, REPO / "docs" / "screenshot_gui.png")
    print("gui", stats, report["steps"])


def test_gui_esc_cancels_a_running_extraction(blender_root, installed_user, two_rooms_blend, tmp_path):
    """Interactive Blender, Esc pressed (Blender's event simulation) while Extract Portals runs
    modally: the operator stops and every datablock is as it was before."""
    out = tmp_path / "cancel"
    proc = blender_root.run(
        "xvfb-run", "-a", "-s", "-screen 0 1280x800x24 +extension GLX", "blender", two_rooms_blend,
        "--enable-event-simulate", "--python", HERE / "gui_smoke.py", "--", out,
        user_resources=installed_user, timeout=240, check=False, OPENPORTALS_MODULE=MODULE,
        OPENPORTALS_GUI_MODE="cancel")
    report_path = out / "gui_report.json"
    assert report_path.is_file(), f"no report (exit {proc.returncode})\n{proc.stdout[-6000:]}\n{proc.stderr[-6000:]}"
    report = json.loads(report_path.read_text())
    assert report["ok"], json.dumps(report, indent=1) + "\n" + proc.stdout[-4000:]
    assert report["operator_result"] == ["RUNNING_MODAL"]
    assert report["after"] == report["before"] and "OpenPortals" not in report["after"]["collections"]
    print("cancel", report["steps"])


def test_light_portals_operator_and_command(blender_root, installed_user, tmp_path):
    """Debian's Blender 4.3: Make Light Portals as an operator on the daylit sample (Cycles
    portal lights facing the rooms), and the light-portals command writing a copy that reopens
    with them."""
    blend = REPO / "sample_blends" / "daylit.blend"
    expr = ("import bpy, json; r = bpy.ops.openportals.light_portals(); "
            "c = bpy.data.collections['OpenPortals Light Portals']; "
            "print('LIGHTS' + json.dumps(dict(result=sorted(r), n=len(c.objects), "
            "portal=all(o.data.cycles.is_portal and o.data.type == 'AREA' for o in c.objects))))")
    proc = blender_root.blender("-b", blend, "--python-exit-code", "1", "--python-expr", expr,
                                user_resources=installed_user, timeout=300)
    line = next(x for x in proc.stdout.splitlines() if x.startswith("LIGHTS"))
    got = json.loads(line[len("LIGHTS"):])
    assert got == {"result": ["FINISHED"], "n": 4, "portal": True}, got  # three windows and a door
    out = tmp_path / "lit.blend"
    proc = blender_root.blender("-b", blend, "-c", EXTENSION_ID, "light-portals", "--out", out,
                                user_resources=installed_user, timeout=300)
    assert out.is_file() and "4 light portal(s)" in proc.stdout, proc.stdout[-3000:] + proc.stderr[-3000:]
    check = ("import bpy; c = bpy.data.collections['OpenPortals Light Portals']; "
             "print('REOPENED', sum(o.data.cycles.is_portal for o in c.objects))")
    proc = blender_root.blender("-b", out, "--python-exit-code", "1", "--python-expr", check,
                                user_resources=installed_user, timeout=120)
    assert "REOPENED 4" in proc.stdout, proc.stdout[-3000:]
