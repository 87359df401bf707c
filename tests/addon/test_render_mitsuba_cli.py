"""``render-mitsuba``: the open .blend rendered in Mitsuba 3 with portalpath, in a fresh process."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from core.render import mitsuba as opm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SAMPLE = os.path.join(ROOT, "sample_blends", "ajar_door.blend")

pytestmark = pytest.mark.skipif(bool(opm.available()), reason=f"Mitsuba render tests skipped: {opm.available()}")


def _run(*args, tmp_path):
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    return subprocess.run([sys.executable, "-m", "tools.openportals", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)


def _render(tmp_path, name, *args):
    out = tmp_path / f"{name}.exr"
    r = _run("render-mitsuba", "--blend", SAMPLE, "--out", str(out), "--size", "24x18", "--threads", "2", *args,
             tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    mi = opm.load()
    return np.array(mi.Bitmap(str(out)), np.float64)[..., :3], r


def test_portalpath_and_path_render_the_same_blend_alike(tmp_path):
    """Both integrators see the same bridged scene: the same size, light in it, means that agree."""
    pp, r = _render(tmp_path, "pp", "--resolution", "48", "--spp", "256")
    assert "portalpath 256 spp at 24x18" in r.stdout and "regions" in r.stdout
    path, _ = _render(tmp_path, "path", "--integrator", "path", "--spp", "256", "--seed", "1")
    assert pp.shape == path.shape == (18, 24, 3)
    assert path.mean() > 0 and (path.mean(axis=-1) > 0).mean() > 0.9  # the lamp lights what the camera sees
    assert abs(pp.mean() - path.mean()) < 0.1 * path.mean(), (pp.mean(), path.mean())


def test_exported_portals_render_the_same_image_as_an_extraction(tmp_path):
    out = tmp_path / "portals"
    r = _run("extract", "--blend", SAMPLE, "--resolution", "48", "--formats", "json", "--out", str(out),
             tmp_path=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    a, _ = _render(tmp_path, "mem", "--resolution", "48", "--spp", "8", "--seed", "3")
    b, _ = _render(tmp_path, "files", "--portals", str(out), "--spp", "8", "--seed", "3")
    assert a.mean() > 0 and np.array_equal(a, b)


@pytest.mark.parametrize("args, message", [
    (["--spp", "0"], "--spp must be positive"), (["--alpha", "1"], "--alpha in [0, 1)"),
    (["--out-kind", "jpg"], "an .exr or .png image"), (["--portals", "nowhere"], "no portals.npz"),
    (["--size", "big"], "WIDTHxHEIGHT"),
])
def test_bad_arguments_are_refused_before_any_work(tmp_path, args, message):
    out = tmp_path / "out" / "image.exr"
    if args[0] == "--out-kind":
        out, args = tmp_path / "out" / f"image.{args[1]}", []
    r = _run("render-mitsuba", "--blend", SAMPLE, "--out", str(out), *args, tmp_path=tmp_path)
    assert r.returncode == 2, r.stderr[-2000:]
    assert message in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


BRIDGE_CHECK = r"""
import json, sys
import bpy
import numpy as np
from tools import openportals
openportals.load()
from openportals.openportals_addon import mitsuba_render as MR
from core.render import mitsuba as opm
bpy.ops.wm.open_mainfile(filepath=sys.argv[1])
sc = bpy.context.scene
sc.render.resolution_x, sc.render.resolution_y, sc.render.resolution_percentage = 32, 20, 100
sc.render.engine = "CYCLES"
c = sc.cycles
c.device, c.samples, c.seed, c.use_denoising, c.use_adaptive_sampling = "CPU", 512, 0, False, False
c.max_bounces = c.diffuse_bounces = 7  # Mitsuba's max_depth 8
sc.render.image_settings.file_format, sc.render.image_settings.color_depth = "OPEN_EXR", "32"
sc.render.filepath = sys.argv[2] + "/cycles.exr"
bpy.ops.render.render(write_still=True)
MR.render_mitsuba(bpy.context, sc, sys.argv[2] + "/mitsuba.exr", MR.RenderOptions("path", 512, threads=2))
mi = opm.load()
a, b = (np.array(mi.Bitmap(sys.argv[2] + f), np.float64)[..., :3].mean(-1) for f in ("/cycles.exr", "/mitsuba.exr"))
blocks = lambda x: x.reshape(5, 4, 8, 4).mean(axis=(1, 3)).ravel()
print(json.dumps({"cycles": a.mean(), "mitsuba": b.mean(), "corr": np.corrcoef(blocks(a), blocks(b))[0, 1]}))
"""


def test_the_bridge_renders_what_cycles_renders(tmp_path):
    """The same .blend in Cycles and through the bridge in Mitsuba's path (7 bounces each): the
    camera, the point lamp's power and the grey walls carry over (measured: means 1.011 apart, blocks
    correlated 0.993)."""
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    r = subprocess.run([sys.executable, "-c", BRIDGE_CHECK, SAMPLE, str(tmp_path)], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert abs(got["mitsuba"] / got["cycles"] - 1) < 0.1, got
    assert got["corr"] > 0.97, got


STRIP = r"""
import sys
import bpy
bpy.ops.wm.open_mainfile(filepath=sys.argv[1])
for ob in list(bpy.data.objects):
    if ob.type == sys.argv[2]:
        bpy.data.objects.remove(ob)
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[3])
"""


@pytest.mark.parametrize("kind, message", [("CAMERA", "has no camera to render from"),
                                           ("LIGHT", "Nothing lights the scene for Mitsuba")])
def test_a_scene_without_a_camera_or_a_light_is_refused(tmp_path, kind, message):
    blend = tmp_path / f"no_{kind.lower()}.blend"
    r = subprocess.run([sys.executable, "-c", STRIP, SAMPLE, kind, str(blend)], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0 and blend.exists(), r.stderr[-2000:]
    out = tmp_path / "image.exr"
    r = _run("render-mitsuba", "--blend", str(blend), "--out", str(out), "--spp", "4", tmp_path=tmp_path)
    assert r.returncode == 1 and message in r.stderr and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert not out.exists()
