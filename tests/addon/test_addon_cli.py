"""The command line in a fresh process, as ``make demo`` and scripts call it (bpy module)."""

import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _run(*args, tmp_path):
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    return subprocess.run([sys.executable, "-m", *args], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=300)


def test_demo_writes_exports_and_picture(tmp_path):
    out = tmp_path / "demo"
    r = _run("tools.demo", "--out", str(out), "--samples", "1", "--size", "64x40", "--resolution", "32",
             tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    for f in ("portals.ply", "portals.json", "portals.gltf", "portals.bin", "stats.json", "overlays.png"):
        assert (out / f).stat().st_size > 0, f
    st = json.loads((out / "stats.json").read_text())
    assert st["regions"] >= 2 and st["portals"] >= 1
    assert "OpenPortals:  30% analyze" in r.stdout  # background progress is printed


def test_failure_exit_codes(tmp_path):
    r = _run("openportals_addon", "extract", "--blend", str(tmp_path / "missing.blend"), "--out", str(tmp_path),
             tmp_path=tmp_path)
    assert r.returncode == 1 and "OpenPortals: failed" in r.stderr and "Traceback" not in r.stderr
    r = _run("openportals_addon", "extract", "--resolution", "many", "--out", str(tmp_path), tmp_path=tmp_path)
    assert r.returncode == 2
    r = _run("openportals_addon", "--help", tmp_path=tmp_path)
    assert r.returncode == 0 and "extract" in r.stdout
