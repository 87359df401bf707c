"""The command line in a fresh process, as ``make demo`` and scripts call it (bpy module)."""

import json
import os
import subprocess
import sys

import pytest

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


SAMPLE = os.path.join(ROOT, "sample_blends", "ajar_door.blend")


def test_failure_exit_codes(tmp_path):
    r = _run("tools.openportals", "extract", "--blend", str(tmp_path / "missing.blend"), "--out", str(tmp_path),
             tmp_path=tmp_path)
    assert r.returncode == 1 and "could not open" in r.stderr and "missing.blend" in r.stderr
    assert "Traceback" not in r.stderr
    r = _run("tools.openportals", "extract", "--resolution", "many", "--out", str(tmp_path), tmp_path=tmp_path)
    assert r.returncode == 2
    r = _run("tools.openportals", "--help", tmp_path=tmp_path)
    assert r.returncode == 0 and "extract" in r.stdout


@pytest.mark.parametrize("args, message", [
    (["--resolution", "0"], "1 to 32767"), (["--resolution", "-5"], "1 to 32767"),
    (["--voxel-size", "0"], "> 0"), (["--budget-mb", "0"], "> 0"), (["--narrowest-opening", "-1"], "> 0"),
    (["--formats", "ply,obj"], "unknown format"), (["--merge", "2"], "from 0"),
    (["--threads", "-1"], "0 (every core)"),
])
def test_out_of_range_arguments_are_refused_before_any_work(tmp_path, args, message):
    out = tmp_path / "out"
    r = _run("tools.openportals", "extract", "--blend", SAMPLE, "--out", str(out), *args, tmp_path=tmp_path)
    assert r.returncode == 2, r.stderr[-2000:]
    assert message in r.stderr and "Traceback" not in r.stderr
    assert "% analyze" not in r.stdout and not out.exists()


def test_unwritable_out_is_refused_before_any_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    r = _run("tools.openportals", "extract", "--blend", SAMPLE, "--out", str(blocker / "out"), tmp_path=tmp_path)
    assert r.returncode == 2 and "cannot write to the output folder" in r.stderr
    assert "% analyze" not in r.stdout


def test_light_portals_command_writes_a_copy_with_the_lights(tmp_path):
    out = tmp_path / "lit.blend"
    sample = os.path.join(ROOT, "sample_blends", "daylit.blend")
    r = _run("tools.openportals", "light-portals", "--blend", sample, "--out", str(out), tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "light portal(s)" in r.stdout and out.stat().st_size > 0
    check = ("import bpy, sys; bpy.ops.wm.open_mainfile(filepath=sys.argv[1]); "
             "c = bpy.data.collections['OpenPortals Light Portals']; "
             "print('PORTALS', sum(o.data.cycles.is_portal for o in c.objects))")
    r = subprocess.run([sys.executable, "-c", check, str(out)], capture_output=True, text=True, timeout=120)
    assert "PORTALS 4" in r.stdout, r.stderr[-2000:]  # the sample's three windows and front door
    r = _run("tools.openportals", "light-portals", "--blend", SAMPLE, "--out", str(tmp_path / "x.blend"),
             tmp_path=tmp_path)
    assert r.returncode == 1 and "gives no light" in r.stderr  # the ajar door is lit by its lamp alone
    assert not (tmp_path / "x.blend").exists()
    r = _run("tools.openportals", "light-portals", "--blend", sample, "--out", str(tmp_path / "x.txt"),
             tmp_path=tmp_path)
    assert r.returncode == 2 and ".blend" in r.stderr


GLAZE = """
import sys, bpy, numpy as np
sys.path.insert(0, sys.argv[1])
from core.scenes import daylit as sd, samples
bpy.ops.wm.open_mainfile(filepath=sys.argv[2])
c, n, u, v = sd.passage_rectangle(sd.daylit(), "window_small")
half = np.abs(u) + np.abs(v) + np.abs(n) * 0.01
lo, hi = c - half - n * 0.1, c + half - n * 0.1          # a pane in the middle of the 0.2 m wall
vv, tt = samples.box(lo, hi)
me = bpy.data.meshes.new("Pane"); me.from_pydata(vv.tolist(), [], tt.tolist()); me.update()
ob = bpy.data.objects.new("Pane", me); bpy.context.scene.collection.objects.link(ob)
mat = bpy.data.materials.new("Glass")
if mat.node_tree is None:
    mat.use_nodes = True
nt = mat.node_tree
out = next(x for x in nt.nodes if x.type == "OUTPUT_MATERIAL")
nt.links.new(nt.nodes.new("ShaderNodeBsdfGlass").outputs[0], out.inputs["Surface"])
me.materials.append(mat)
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[3])
"""


def test_glass_flag_of_the_command_line(tmp_path):
    """A pane of glass in daylit's small window: an opening by default (4 portals), a wall with
    --glass wall (3); the extraction warns about the glass it left out."""
    glazed = tmp_path / "glazed.blend"
    r = subprocess.run([sys.executable, "-c", GLAZE, ROOT, os.path.join(ROOT, "sample_blends", "daylit.blend"),
                        str(glazed)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    check = ("import bpy, sys; bpy.ops.wm.open_mainfile(filepath=sys.argv[1]); "
             "c = bpy.data.collections['OpenPortals Light Portals']; "
             "print('PORTALS', sum(o.data.cycles.is_portal for o in c.objects))")
    for flag, want in ((), 4), (("--glass", "wall"), 3):
        out = tmp_path / f"lit{len(flag)}.blend"
        r = _run("tools.openportals", "light-portals", "--blend", str(glazed), "--out", str(out), *flag,
                 tmp_path=tmp_path)
        assert r.returncode == 0, r.stderr[-2000:]
        r = subprocess.run([sys.executable, "-c", check, str(out)], capture_output=True, text=True, timeout=120)
        assert f"PORTALS {want}" in r.stdout, (flag, r.stdout[-500:], r.stderr[-2000:])
    r = _run("tools.openportals", "extract", "--blend", str(glazed), "--out", str(tmp_path / "ex"),
             "--resolution", "64", tmp_path=tmp_path)
    assert r.returncode == 0 and "see-through" in r.stderr and "Pane" in r.stderr, r.stderr[-2000:]


SUNLIT = """
import os, sys
sys.path.insert(0, sys.argv[1])
import bpy
bpy.ops.wm.open_mainfile(filepath=sys.argv[2])
world = bpy.data.worlds.new("sunrise")
world.use_nodes = True
nt = world.node_tree
env = nt.nodes.new("ShaderNodeTexEnvironment")
env.image = bpy.data.images.load(os.path.join(bpy.utils.system_resource("DATAFILES", path="studiolights/world"),
                                              "sunrise.exr"))
nt.links.new(env.outputs["Color"], next(n for n in nt.nodes if n.type == "BACKGROUND").inputs["Color"])
bpy.context.scene.world = world
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[3])
"""


def test_under_a_photographed_sun_no_portal_is_made_unless_the_sun_becomes_a_lamp(tmp_path):
    """Daylit under Blender's own 'sunrise' map: light-portals refuses (exit 1, the reason and the
    fix named, nothing written); with --sun-lamp it writes the portals and the Sun lamp."""
    sunlit = tmp_path / "sunlit.blend"
    r = subprocess.run([sys.executable, "-c", SUNLIT, ROOT, os.path.join(ROOT, "sample_blends", "daylit.blend"),
                        str(sunlit)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    out = tmp_path / "lit.blend"
    r = _run("tools.openportals", "light-portals", "--blend", str(sunlit), "--out", str(out), tmp_path=tmp_path)
    assert r.returncode == 1 and "has a sun" in r.stderr and "--sun-lamp" in r.stderr, r.stderr[-2000:]
    assert "Traceback" not in r.stderr and not out.exists()
    r = _run("tools.openportals", "light-portals", "--blend", str(sunlit), "--out", str(out), "--sun-lamp",
             tmp_path=tmp_path)
    assert r.returncode == 0 and "Sun lamp" in r.stdout, r.stderr[-2000:]
    check = ("import bpy, sys; bpy.ops.wm.open_mainfile(filepath=sys.argv[1]); "
             "c = bpy.data.collections['OpenPortals Light Portals']; "
             "print('PORTALS', sum(o.data.cycles.is_portal for o in c.objects), "
             "'SUNS', sum(o.type == 'LIGHT' and o.data.type == 'SUN' for o in bpy.data.objects))")
    r = subprocess.run([sys.executable, "-c", check, str(out)], capture_output=True, text=True, timeout=120)
    assert "PORTALS 4 SUNS 1" in r.stdout, (r.stdout[-500:], r.stderr[-2000:])


VDB_CHECK = r"""
import json, os, sys
import bpy
import numpy as np
sys.path.append(os.path.join(bpy.utils.resource_path("LOCAL"), "python", "lib",
                             f"python{sys.version_info.major}.{sys.version_info.minor}", "site-packages"))
try:
    import openvdb
except ImportError:
    import pyopenvdb as openvdb
a = np.load(sys.argv[1] + "/portals.npz")
g = openvdb.read(sys.argv[1] + "/portals.vdb", "labels")
got = np.zeros(a["labels"].shape, np.int32)
g.copyToArray(got)
centre = np.asarray(g.transform.indexToWorld((1, 2, 3)))
want = a["origin"] + a["voxel_size"] * (np.array([1, 2, 3]) + 0.5)
print(json.dumps({"same": bool(np.array_equal(got, a["labels"])), "frame": float(np.abs(centre - want).max()),
                  "regions": int(a["labels"].max())}))
"""


def test_the_json_export_writes_the_label_grid_as_openvdb(tmp_path):
    """Where Blender's Python has OpenVDB, ``portals.vdb`` holds the NPZ's labels on the same frame."""
    out = tmp_path / "x"
    r = _run("tools.openportals", "extract", "--blend", SAMPLE, "--resolution", "48", "--formats", "json",
             "--out", str(out), tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    import glob
    import importlib.util
    package = os.path.dirname(importlib.util.find_spec("bpy").origin)
    bundled = glob.glob(os.path.join(package, "*", "python", "lib", "python*", "site-packages", "*openvdb*"))
    if not bundled:
        assert not (out / "portals.vdb").exists()
        pytest.skip("this Blender's Python has no OpenVDB module")
    assert (out / "portals.vdb").exists(), bundled
    r = subprocess.run([sys.executable, "-c", VDB_CHECK, str(out)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["same"] and got["frame"] < 1e-9 and got["regions"] >= 2, got
