"""Seconds per stage of the whole Extract Portals operator, through the add-on in bpy.

    python bench/bench_operator.py [--resolutions 128 256] [--scenes oa_rpg3dm2 million]

Run with a Python that has the ``bpy`` module (the project's .venv). The add-on is this
checkout, imported as a package and registered (the code the installed extension runs).
Each scene and resolution runs in a fresh process, through the operator's own steps
(``operators.extract_scene`` split where it can be timed): ``gather`` (``session.prepare``:
the triangles of the visible objects in world space, and the settings; the depsgraph is
evaluated first, as the viewport has done in the UI before the button is pressed), then ``core.extract``
(``voxelize``, ``analyze``, ``polygons``: the portal meshes), then ``blender_data``
(``objects.build``: the collection, the region and portal objects and their materials).

Scenes: a scene of ../shared/scenes, imported with Blender's OBJ importer; ``million``, a
closed 12 x 10 x 3 m room holding twelve ico spheres of subdivision 7 (81,920 triangles each) and four subdivided
tables, about 1.0 M triangles in 17 objects. Prints one JSON line per run, then a table.
The goal: no stage outside ``analyze`` takes longer than ``analyze``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STAGES = ("gather", "voxelize", "analyze", "polygons", "blender_data")


def load_addon():
    """This checkout as the package ``openportals``, registered in bpy."""
    spec = importlib.util.spec_from_file_location("openportals", ROOT / "__init__.py",
                                                  submodule_search_locations=[str(ROOT)])
    mod = importlib.util.module_from_spec(spec)
    sys.modules["openportals"] = mod
    spec.loader.exec_module(mod)
    mod.register()
    from openportals.openportals_addon import operators
    return operators


def million_triangles(bpy):
    """A closed room with twelve finely subdivided spheres and four subdivided tables."""
    sys.path.insert(0, str(ROOT / "tests" / "addon"))
    import bpy_scenes
    scene = bpy.context.scene
    L, W, H, T = 12.0, 10.0, 3.0, 0.2
    walls = {"Floor": ((-T, -T, -T), (L + T, W + T, 0)), "Ceiling": ((-T, -T, H), (L + T, W + T, H + T)),
             "WallWest": ((-T, 0, 0), (0, W, H)), "WallEast": ((L, 0, 0), (L + T, W, H)),
             "WallSouth": ((-T, -T, 0), (L + T, 0, H)), "WallNorth": ((-T, W, 0), (L + T, W + T, H))}
    for name, (lo, hi) in walls.items():
        bpy_scenes.add_box(bpy, scene, name, lo, hi)
    for i in range(12):
        x, y = 1.5 + 3.0 * (i % 4), 2.0 + 3.0 * (i // 4)
        bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=7, radius=0.6, location=(x, y, 1.5))
    for i in range(4):
        bpy.ops.mesh.primitive_cube_add(size=1.0, location=(3.0 + 2.0 * i, 8.8, 0.75), scale=(0.8, 0.5, 0.04))
        ob = bpy.context.active_object
        mod = ob.modifiers.new("Subdivide", "SUBSURF")
        mod.subdivision_type, mod.levels, mod.render_levels = "SIMPLE", 5, 5


def child(scene_name: str, resolution: int) -> dict:
    import bpy
    operators = load_addon()
    import openportals.core as core
    from openportals.openportals_addon import session
    bpy.ops.wm.read_homefile(use_empty=True)
    if scene_name == "million":
        million_triangles(bpy)
    else:
        path = ROOT.parent / "shared" / "scenes" / scene_name / f"{scene_name}.obj"  # as tests/core/scenes.py
        if not path.is_file():
            return {"scene": scene_name, "missing": True}
        bpy.ops.wm.obj_import(filepath=str(path))
    context, scene = bpy.context, bpy.context.scene
    scene.openportals.resolution = resolution
    context.evaluated_depsgraph_get()  # evaluated already in the UI, where the viewport shows the scene
    t = time.perf_counter()
    settings, v, tri, info = session.prepare(context, scene)
    gather = time.perf_counter() - t
    ex = core.extract(v, tri, settings)
    stats = operators.finish(scene, ex, info, session.key(settings, v, tri))
    sec = dict(stats["seconds"], gather=gather)
    return {"scene": scene_name, "resolution": resolution, "triangles": info["triangles"],
            "objects": len(info["objects"]), "shape": stats["shape"], "regions": stats["regions"],
            "portals": stats["portals"], "seconds": {k: round(float(x), 4) for k, x in sec.items()},
            "load": os.getloadavg()[0]}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolutions", type=int, nargs="+", default=[128, 256])
    ap.add_argument("--scenes", nargs="+", default=["oa_rpg3dm2", "million"])
    ap.add_argument("--child", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        print("BENCH " + json.dumps(child(a.child, a.resolutions[0])), flush=True)
        return
    rows = []
    env = dict(os.environ, BLENDER_USER_RESOURCES=tempfile.mkdtemp(prefix="openportals-bench-"))
    for scene in a.scenes:
        for res in a.resolutions:
            p = subprocess.run([sys.executable, __file__, "--child", scene, "--resolutions", str(res)],
                               capture_output=True, text=True, env=env)
            line = [x for x in p.stdout.splitlines() if x.startswith("BENCH ")]
            if p.returncode != 0 or not line:
                print(p.stderr[-2000:], file=sys.stderr)
                continue
            row = json.loads(line[-1][6:])
            print(json.dumps(row), flush=True)
            rows.append(row)
    print("\n| scene | triangles | resolution | grid | load | " + " | ".join(STAGES) + " | slowest outside analyze |")
    print("|---|---|---|---|---|" + "---|" * len(STAGES) + "---|")
    for r in rows:
        if r.get("missing"):
            continue
        s = r["seconds"]
        worst = max((k for k in STAGES if k != "analyze"), key=lambda k: s[k])
        verdict = f"{worst} {s[worst] / s['analyze']:.2f}x analyze"
        print(f"| {r['scene']} | {r['triangles']:,} | {r['resolution']} | {'×'.join(map(str, r['shape']))} | "
              f"{r['load']:.1f} | " + " | ".join(f"{s[k]:.2f}" for k in STAGES) + f" | {verdict} |")


if __name__ == "__main__":
    main()
