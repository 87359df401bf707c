"""Write the sample scenes (core/scenes) as compressed .blend files with a camera and a light or a sky.

    python -m tools.make_sample_blends [--out sample_blends] [--only ajar_door ...]
    tools/blender_root.sh exec blender -b --factory-startup --python tools/make_sample_blends.py -- [--out ...]

The committed files are written by the second form, Blender 4.3 (the test tier's binary):
Blender 5.x opens 4.3 files, but 4.3 cannot open files saved by bpy 5.0 (it falls back to
its startup scene), so files saved by the PyPI bpy would only work in Blender 5.

Geometry comes from the bpy-free :mod:`core.scenes.samples` and the objects are made by the
add-on's :mod:`openportals_addon.sample_scene`, so the core tests, the add-on's built-in sample
and these files share one source; a test rebuilds the files and compares them with the committed
ones.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _load(name, path):
    """Load one file of the project by path: the core's samples need only NumPy and the add-on's
    sample builder only bpy, while importing the packages would need connected-components-3d,
    which a stock Blender does not have."""
    spec = importlib.util.spec_from_file_location(name, os.path.join(_ROOT, *path.split("/")))
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


def _load_package(name, path):
    spec = importlib.util.spec_from_file_location(name, os.path.join(_ROOT, *path.split("/"), "__init__.py"),
                                                  submodule_search_locations=[os.path.join(_ROOT, *path.split("/"))])
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


scenes = _load_package("openportals_scenes", "core/scenes")


def build_blend(scene, path: str) -> str:
    """Reset Blender to an empty file, build ``scene`` in it and save it compressed to ``path``."""
    import bpy

    builder = _load("openportals_sample_scene", "openportals_addon/sample_scene.py")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    builder.build(bpy.context.scene, scene)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    if os.path.exists(path):
        os.remove(path)  # no .blend1 backup beside the committed file
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(path), compress=True)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="sample_blends", help="output folder")
    ap.add_argument("--only", nargs="*", choices=scenes.SAMPLE_NAMES, default=None)
    if argv is None:
        argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
        if "--" not in sys.argv and any(a.endswith(".blend") or a == "--python" for a in sys.argv):
            argv = []  # run inside Blender without our own arguments
    args = ap.parse_args(argv)
    for name in args.only or scenes.SAMPLE_NAMES:
        path = os.path.join(args.out, f"{name}.blend")
        build_blend(scenes.sample_scene(name), path)
        print(f"{path}: {os.path.getsize(path) / 1024:.0f} KiB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
