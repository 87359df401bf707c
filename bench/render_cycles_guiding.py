"""Cycles with path guiding against plain Cycles, at equal time, on the scenes of render_portals.py.

    .venv/bin/python bench/render_cycles_guiding.py [--quick] [--scenes ajar_door ...] [--out DIR]

What a Blender user already has for light that squeezes through a gap: Cycles' path guiding
(Intel Open Path Guiding Library, CPU only). The scenes are those of ``bench/render_portals.py``
(the same triangles, grey diffuse, the same square lamp, camera and 60 degree lens), rebuilt in
bpy. Cycles CPU, one thread pinned to one core, denoising and adaptive sampling off, up to 7
bounces (Mitsuba's ``max_depth`` 8). Each variant renders at a few sample counts, 3 seeds each;
the RMSE is against a long plain render (two halves of different seeds; the reference's own
noise is taken out, as in render_portals.py). The ratio is plain Cycles' RMSE over guided
Cycles' at equal CPU time, sqrt(MSE_plain * CPU_plain / (MSE_guided * CPU_guided)), and at equal
samples. ``render_portals.py --cycles`` runs this and puts its ratios beside portalpath's.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

import bpy
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "bench"))

import light_portals_scene as S  # noqa: E402  (Cycles settings, a pinned one-core render)
import render_portals as RP  # noqa: E402  (the scenes; Mitsuba is not loaded)


def grey_material(colour):
    m = bpy.data.materials.new("grey")
    m.use_nodes = True
    nt = m.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    diff = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diff.inputs["Color"].default_value = (*[float(c) for c in colour], 1.0)
    nt.links.new(diff.outputs["BSDF"], out.inputs["Surface"])
    return m


def build(spec):
    """An empty file with the scene ``spec`` of render_portals.scenes(): (parts, camera, target,
    lights); Mitsuba's square lights become area lights of the same size and radiance."""
    import mathutils
    parts, camera, target, lights = spec
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    for name, v, t, colour in parts:
        me = bpy.data.meshes.new(str(name))
        me.from_pydata([tuple(map(float, p)) for p in v], [], [tuple(map(int, f)) for f in t])
        me.materials.append(grey_material(colour))
        scene.collection.objects.link(bpy.data.objects.new(str(name), me))
    for i, light in enumerate(lights):
        if light["type"] != "square":
            raise ValueError("only square lights are rebuilt in Cycles")
        data = bpy.data.lights.new(f"light_{i}", type="AREA")
        data.shape = "SQUARE"
        data.size = float(light["size"])
        # Cycles' area light of power P emits radiance P / (pi * A) on its front (-Z) side (times 1/4,
        # its documented convention; only ratios within Cycles are reported, so the scale is moot)
        data.energy = float(light["radiance"]) * math.pi * float(light["size"]) ** 2
        ob = bpy.data.objects.new(f"light_{i}", data)
        ob.location = tuple(float(x) for x in light["centre"])
        if not light.get("down", True):
            ob.rotation_euler = (math.pi, 0.0, 0.0)
        scene.collection.objects.link(ob)
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.data.sensor_fit = "HORIZONTAL"
    cam.data.angle = math.radians(60.0)
    cam.location = tuple(float(x) for x in camera)
    direction = mathutils.Vector(tuple(float(x) for x in np.asarray(target) - np.asarray(camera)))
    cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    scene.collection.objects.link(cam)
    scene.camera = cam
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0, 0, 0, 1)
    scene.world = world
    return scene


def render(scene, spp, seed, size, guiding):
    """(linear RGB (h, w, 3), CPU seconds) of one render: light_portals_scene's Cycles settings
    with 7 bounces, guiding on or off."""
    scene.cycles.use_guiding = bool(guiding)
    img, _, cpu = S.render(scene, spp, seed=seed, size=size, threads=1, bounces=7)
    return np.asarray(img, np.float64), cpu


def reference(scene, spp, size, chunk=1024):
    halves = []
    for h in range(2):
        n = max(1, spp // 2 // chunk)
        halves.append(np.mean([render(scene, chunk, 10_000 + 1000 * h + i, size, False)[0] for i in range(n)], axis=0))
    a, b = halves
    return (a + b) / 2, np.mean((a - b) ** 2, axis=-1) / 4


def run_scene(name, spec, a):
    scene = build(spec)
    bpy.context.view_layer.update()
    ref, var = reference(scene, a.ref_spp, a.size)
    out = {"scene": name, "ref_spp": a.ref_spp, "ref_mean": float(ref.mean())}
    for variant, guiding in (("plain", False), ("guiding", True)):
        rows = []
        for spp in a.spp:
            runs = [render(scene, spp, 100 + 17 * r + spp, a.size, guiding) for r in range(a.repeat)]
            mse = max(float(np.mean([np.mean(np.mean((img - ref) ** 2, axis=-1) - var) for img, _ in runs])), 1e-30)
            rows.append({"spp": spp, "mse": mse, "cpu_s": float(np.mean([c for _, c in runs]))})
        out[variant] = rows
    out["ratio_equal_time"] = [float(math.sqrt(p["mse"] * p["cpu_s"] / (q["mse"] * q["cpu_s"])))
                               for p, q in zip(out["plain"], out["guiding"])]
    out["ratio_equal_spp"] = [float(math.sqrt(p["mse"] / q["mse"])) for p, q in zip(out["plain"], out["guiding"])]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--scenes", nargs="+", default=None)
    ap.add_argument("--out", default=None, help="write render_cycles_guiding.json here")
    ap.add_argument("--size", type=int, nargs=2, default=None)
    a = ap.parse_args(argv)
    a.size = tuple(a.size) if a.size else ((48, 36) if a.quick else (64, 48))
    a.spp = [16, 64] if a.quick else [32, 128, 512]
    a.ref_spp = 2048 if a.quick else 8192
    a.repeat = 2 if a.quick else 3
    load0 = os.getloadavg()
    print(f"Blender {bpy.app.version_string} Cycles CPU, 1 thread, {a.size[0]}x{a.size[1]} px; load "
          f"{load0[0]:.2f} {load0[1]:.2f} (1, 5 min) on {os.cpu_count()} cores", flush=True)
    results = []
    for name, spec in RP.scenes().items():
        if a.scenes and name not in a.scenes:
            continue
        res = run_scene(name, spec, a)
        results.append(res)
        print(f"{name}: plain/guiding RMSE at equal time " + ", ".join(f"{x:.2f}" for x in res["ratio_equal_time"])
              + "; at equal samples " + ", ".join(f"{x:.2f}" for x in res["ratio_equal_spp"]) + " ("
              + ", ".join(f"{r['spp']} spp {r['cpu_s']:.2f}/{g['cpu_s']:.2f} CPU s" for r, g in
                          zip(res["plain"], res["guiding"])) + ")", flush=True)
    if a.out:
        os.makedirs(a.out, exist_ok=True)
        with open(os.path.join(a.out, "render_cycles_guiding.json"), "w", encoding="utf-8") as f:
            json.dump({"load_start": load0, "load_end": os.getloadavg(), "size": a.size, "results": results}, f,
                      indent=1)


if __name__ == "__main__":
    main()
