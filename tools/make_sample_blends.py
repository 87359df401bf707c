"""Write the sample scenes (core/samples.py) as compressed .blend files with a camera and a light.

    python -m tools.make_sample_blends [--out sample_blends] [--only ajar_door ...]
    tools/blender_root.sh exec blender -b --factory-startup --python tools/make_sample_blends.py -- [--out ...]

The committed files are written by the second form, Blender 4.3 (the test tier's binary):
Blender 5.x opens 4.3 files, but 4.3 cannot open files saved by bpy 5.0 (it falls back to
its startup scene), so files saved by the PyPI bpy would only work in Blender 5.

Geometry comes from the bpy-free :mod:`core.samples`, so the core tests and these files share
one source; a test rebuilds the files and compares them with the committed ones.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

import numpy as np

import importlib.util

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Load core/samples.py by path: it needs only NumPy, while importing the core package would
# need connected-components-3d, which a stock Blender does not have.
_spec = importlib.util.spec_from_file_location("openportals_samples", os.path.join(_ROOT, "core", "samples.py"))
samples = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = samples  # dataclasses look their module up by name
_spec.loader.exec_module(samples)


def _look_at_euler(eye, target):
    """Euler XYZ rotation that points a Blender camera (looking down its -Z) from eye at target."""
    d = np.asarray(target, float) - np.asarray(eye, float)
    yaw = math.atan2(d[1], d[0]) - math.pi / 2
    pitch = math.atan2(d[2], math.hypot(d[0], d[1]))
    return (math.pi / 2 + pitch, 0.0, yaw)


def build_blend(scene: samples.SampleScene, path: str) -> str:
    """Reset Blender to an empty file, build ``scene`` in it and save it compressed to ``path``."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    collection = bpy.context.scene.collection
    for part in scene.parts:
        mesh = bpy.data.meshes.new(part.name)
        mesh.from_pydata(part.vertices.tolist(), [], part.triangles.tolist())
        mesh.validate()
        mesh.update()
        obj = bpy.data.objects.new(part.name, mesh)
        collection.objects.link(obj)

    cam_data = bpy.data.cameras.new("Camera")
    cam_data.lens = 24
    cam = bpy.data.objects.new("Camera", cam_data)
    cam.location = tuple(scene.camera)
    cam.rotation_euler = _look_at_euler(scene.camera, scene.camera_target)
    collection.objects.link(cam)
    bpy.context.scene.camera = cam

    light_data = bpy.data.lights.new("Light", type="POINT")
    light_data.energy = 500.0
    light_data.shadow_soft_size = 0.1
    light = bpy.data.objects.new("Light", light_data)
    light.location = tuple(scene.light)
    collection.objects.link(light)

    # Keep the parameters with the file so a reader can rebuild it.
    bpy.context.scene["openportals_sample"] = scene.name
    bpy.context.scene["openportals_params"] = repr(scene.params)

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    if os.path.exists(path):
        os.remove(path)  # no .blend1 backup beside the committed file
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(path), compress=True)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="sample_blends", help="output folder")
    ap.add_argument("--only", nargs="*", choices=samples.SAMPLE_NAMES, default=None)
    if argv is None:
        argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
        if "--" not in sys.argv and any(a.endswith(".blend") or a == "--python" for a in sys.argv):
            argv = []  # run inside Blender without our own arguments
    args = ap.parse_args(argv)
    for name in args.only or samples.SAMPLE_NAMES:
        path = os.path.join(args.out, f"{name}.blend")
        build_blend(samples.sample_scene(name), path)
        print(f"{path}: {os.path.getsize(path) / 1024:.0f} KiB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
