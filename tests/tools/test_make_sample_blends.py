"""The committed sample_blends/ are what tools/make_sample_blends.py builds from core.scenes.samples."""

import os

import numpy as np
import pytest

bpy = pytest.importorskip("bpy")

from core import scenes  # noqa: E402
from tools.make_sample_blends import build_blend  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _read(path):
    bpy.ops.wm.open_mainfile(filepath=path)
    meshes = {}
    for obj in bpy.data.objects:
        if obj.type == "MESH":
            co = np.array([v.co[:] for v in obj.data.vertices])
            tris = np.array([p.vertices[:] for p in obj.data.polygons])
            meshes[obj.name] = (co, tris)
    kinds = sorted(o.type for o in bpy.data.objects)
    cam = np.array(bpy.data.objects["Camera"].location[:])
    light = bpy.data.objects["Light"].location[:] if "Light" in bpy.data.objects else None
    return meshes, kinds, cam, light


@pytest.mark.parametrize("name", scenes.SAMPLE_NAMES)
def test_committed_blend_matches_a_rebuild(name, tmp_path):
    committed = os.path.join(ROOT, "sample_blends", f"{name}.blend")
    assert os.path.getsize(committed) < 1_000_000
    scene = scenes.sample_scene(name)
    fresh = build_blend(scene, str(tmp_path / f"{name}.blend"))
    a, b = _read(committed), _read(fresh)
    assert a[1] == b[1] and "CAMERA" in a[1] and ("LIGHT" in a[1]) == (not scene.world)
    assert set(a[0]) == {p.name for p in scene.parts} == set(b[0])
    for part in scene.parts:
        co, tris = a[0][part.name]
        np.testing.assert_allclose(co, part.vertices, atol=1e-5)
        np.testing.assert_array_equal(tris, part.triangles)
    np.testing.assert_allclose(a[2], scene.camera, atol=1e-5)
    if scene.world:  # lit by the sky alone: a world that gives light, no lamp
        assert bpy.data.worlds and a[3] is None
    else:
        np.testing.assert_allclose(a[3], scene.light, atol=1e-5)
