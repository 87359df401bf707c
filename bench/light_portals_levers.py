"""Where the cost of Cycles light portals goes: each setting measured at equal time on the daylit sample.

    .venv/bin/python bench/light_portals_levers.py [--out docs] [--samples 64] [--reference 1024]

For each world (uniform white, Sky Texture, an HDRI-like environment image) the daylit room is
rendered with no portals and with the product's portals under one setting at a time: the
world's importance sampling (``world.cycles.sampling_method`` Automatic, Manual at 256, None),
the light tree off, ``max_bounces`` of the portal lights, a larger image. Every setting is applied to
the no-portal baseline too. For each: the CPU seconds of a 1-sample render (the fixed cost of a
render: sync, the world's importance map), the CPU seconds per further sample, and the RMSE
against a long reference, its own noise taken out (two half references of different seeds).
The equal-time ratio is that of long renders, where the fixed cost is paid off:
sqrt(MSE_none * cost_none / (MSE_x * cost_x)) with per-sample costs, against the no-portal
render with the same setting and against the no-portal render with the defaults. The two variants
alternate within each repeat. One render thread.
Writes ``docs/light_portals_levers.csv``.
"""

from __future__ import annotations

import argparse
import csv
import importlib
import os
import sys

import bpy  # noqa: F401  (before the add-on modules)
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from bench import light_portals_scene as S  # noqa: E402  (loads the extension as the package openportals)
from core.scenes import daylit as sd  # noqa: E402

LP = importlib.import_module("openportals.openportals_addon.light_portals")  # the installed extension's

# name: (variant, scene settings); every portal setting next to the same setting without portals
LEVERS = {
    "default (Automatic)": {},
    "world sampling Manual 256": {"method": "MANUAL", "resolution": 256},
    "world sampling None": {"method": "NONE"},
    "light tree off": {"light_tree": False},
    "portal lights max_bounces 1": {"portal_bounces": 1},
    "192 x 144 pixels": {"size": (192, 144)},
}


def apply(scene, rects, *, method="AUTOMATIC", resolution=1024, light_tree=True, portal_bounces=None, **_):
    LP.remove_light_portals()
    if rects:
        for ob in LP.build_light_portals(scene, rects):
            if portal_bounces is not None:
                ob.data.cycles.max_bounces = portal_bounces
    scene.world.cycles.sampling_method = method
    scene.world.cycles.sample_map_resolution = resolution
    scene.cycles.use_light_tree = light_tree


def reference(scene, rects, n, size):
    """Mean of two half references (seeds 1000, 1001) and the variance of that mean's noise."""
    apply(scene, rects)
    a, _, _ = S.render(scene, n // 2, size=size, seed=1000)
    b, _, _ = S.render(scene, n // 2, size=size, seed=1001)
    return (a + b) / 2, float(np.mean((a - b) ** 2)) / 4


def measure(scene, variants, lever, n, refs, repeats):
    """Per variant, per repeat: (CPU s of 1 sample, CPU s per further sample, MSE less the
    reference's noise); the variants alternate within each repeat, so load drift hits both."""
    size = lever.get("size", (96, 72))
    if size not in refs:
        refs[size] = reference(scene, refs["rects"], refs["n"], size)
    ref, ref_var = refs[size]
    out = {v: [] for v in variants}
    for rep in range(repeats):
        for v, rects in variants.items():
            apply(scene, rects, **lever)
            _, _, fixed = S.render(scene, 1, size=size, seed=rep)
            img, _, cpu = S.render(scene, n, size=size, seed=rep)
            out[v].append((fixed, (cpu - fixed) / (n - 1), max(S.rmse(img, ref) ** 2 - ref_var, 1e-12)))
    return {v: np.array(x) for v, x in out.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    ap.add_argument("--samples", type=int, default=64)
    ap.add_argument("--reference", type=int, default=1024)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--worlds", default="uniform,sky,hdri")
    ap.add_argument("--settings", default=",".join(LEVERS), help="which settings, by name, comma-separated")
    args = ap.parse_args(argv)
    path = os.path.join(args.out, "light_portals_levers.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["world", "setting", "fixed_cpu_s_none", "fixed_cpu_s_product", "cpu_ms_per_sample_none",
                    "cpu_ms_per_sample_product", "sample_cost_ratio", "rmse_ratio_equal_samples",
                    "rmse_ratio_equal_time_long", "rmse_ratio_equal_time_long_vs_default_none", "load"])
        for world in args.worlds.split(","):
            sample = sd.daylit_scene("daylit")
            scene = S.build(sample, world=world)
            S.render(scene, 4)  # the kernels load on the first render
            found, _ = LP.find_openings(bpy.context, scene)
            refs = {"rects": list(found.exterior), "n": args.reference}
            default = None
            for name in args.settings.split(","):
                lever = LEVERS[name]
                r = measure(scene, {"none": [], "product": list(found.exterior)}, lever, args.samples, refs,
                            args.repeats)
                (f0, c0, m0), (f1, c1, m1) = r["none"].mean(0), r["product"].mean(0)
                default = default or (c0, m0)
                row = [world, name, f"{f0:.3f}", f"{f1:.3f}", f"{c0 * 1e3:.2f}", f"{c1 * 1e3:.2f}",
                       f"{c1 / c0:.2f}", f"{np.sqrt(m0 / m1):.2f}", f"{np.sqrt(m0 * c0 / (m1 * c1)):.2f}",
                       f"{np.sqrt(default[1] * default[0] / (m1 * c1)):.2f}", f"{os.getloadavg()[0]:.1f}"]
                w.writerow(row)
                f.flush()
                print(" | ".join(row), flush=True)
    print("wrote", path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
