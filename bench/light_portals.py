"""Cycles light portals made from the openings, measured at equal samples and at equal time.

    .venv/bin/python bench/light_portals.py [--full] [--out docs]      # about 5.5 minutes; --full: the long curves
    .venv/bin/python bench/light_portals_chart.py                     # the charts (matplotlib; make bench installs it)

Scenes (``core.scenes.daylit``): the daylit interior (three windows, an open door, a back room
behind a door ajar) under a uniform white sky, a Sky Texture and an HDRI-like environment image,
the Ajar Door with a window in the back room under the uniform sky, and the room of the issue's own
measurement (``bench/light_portals_room.py``: 6 x 4 x 3 m, one 1 x 1 m window) under the uniform
sky and the Sky Texture, at 16 and 32 samples in the default run (128 and 256 without portals). Variants: no portals, the
product's light portals (``openportals_addon.light_portals.find_openings``, built as
``make_light_portals`` builds them), and hand-placed portals from the generator's exact rectangles.
Cycles CPU, one thread per render, fixed seeds, denoising and adaptive sampling off, the scene's
settings otherwise Blender's defaults (world sampling Automatic, light tree on) for every variant,
96 x 72 pixels. The no-portal variant also renders 4x the largest sample count, so that its curve
spans the portal renders' times. RMSE is against a reference (hand portals, two halves of
different seeds) with the reference's own noise taken out: RMSE^2 - var(reference), var from the
halves. Writes ``docs/light_portals.csv``, ``light_portals_summary.json`` and ``light_portals_renders.png``.
"""

from __future__ import annotations

import argparse
import csv
import importlib
import json
import os
import sys
import time

import bpy  # noqa: F401  (before the add-on modules)
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from bench import light_portals_room as room  # noqa: E402
from bench import light_portals_scene as S  # noqa: E402  (loads the extension as the package openportals)
from core.io import picture  # noqa: E402
from core.scenes import daylit as sd  # noqa: E402
from core.scenes import samples  # noqa: E402

LP = importlib.import_module("openportals.openportals_addon.light_portals")  # the installed extension's

CASES = (("daylit", "uniform"), ("daylit", "sky"), ("daylit", "hdri"), ("ajar_door_to_sky", "uniform"),
         (room.NAME, "uniform"), (room.NAME, "sky"))
VARIANTS = ("none", "product", "hand")
# The default run gives the room fewer, smaller counts (32 is the issue's), to stay near 7 minutes.
# Its portal renders pay a fixed cost of 1-2 CPU s, so its no-portal curve goes to 8x, not 4x, to span them.
RUNS = {"default": dict(samples=(4, 16, 64), repeats=2, reference=512, case_samples={room.NAME: (16, 32)},
                        case_none={room.NAME: (128, 256)}),
        "full": dict(samples=(4, 8, 16, 32, 64, 128, 256), repeats=3, reference=2048)}
COLUMNS = ["scene", "world", "repeat", "variant", "samples", "seconds", "cpu_seconds", "rmse", "rmse_raw"]


def scene_of(name):
    """The SampleScene of a case and the names of its openings to the world."""
    if name == room.NAME:
        return room.one_window_room(), room.EXTERIOR
    return sd.daylit_scene(name), sd.EXTERIOR[name]


def hand_rectangles(sample, names):
    return [sd.passage_rectangle(sample, n) for n in names]


def reference(scene, rects, n):
    """The mean of two half references (seeds 1000, 1001) and the variance of its noise per value."""
    LP.build_light_portals(scene, rects)
    a, _, _ = S.render(scene, n // 2, seed=1000)
    b, _, _ = S.render(scene, n // 2, seed=1001)
    return (a + b) / 2, float(np.mean((a - b) ** 2)) / 4


def run_case(name, world, run, writer):
    """Reference, then every sample count with the three variants in turn (load drift hits all)."""
    sample, exterior = scene_of(name)
    scene = S.build(sample, world=world)
    S.render(scene, 4)  # warm-up: the first render of a process loads the kernels
    t = time.perf_counter()
    found, _ = LP.find_openings(bpy.context, scene)
    info = {"find_seconds": round(time.perf_counter() - t, 3), "openings": len(found.exterior),
            "expected": len(exterior), "interior_openings": len(found.interior),
            "load_before": os.getloadavg()[0],
            "rectangles": [{"centre": r.centre.round(4).tolist(), "normal": r.normal.round(4).tolist(),
                            "sides": (2 * np.abs(r.u + r.v)).round(4).tolist()} for r in found.exterior]}
    rects = {"none": [], "product": list(found.exterior), "hand": hand_rectangles(sample, exterior)}
    t = time.perf_counter()
    ref, ref_var = reference(scene, rects["hand"], run["reference"])
    info["reference_rmse"] = round(float(np.sqrt(ref_var)), 6)
    print(f"{name}/{world}: reference {run['reference']} samples in {time.perf_counter() - t:.1f} s; {info}",
          flush=True)
    shots = {"reference": ref}
    counts = tuple(run.get("case_samples", {}).get(name, run["samples"]))
    top = max(counts)
    for rep in range(run["repeats"]):
        for n in counts + tuple(run.get("case_none", {}).get(name, (4 * top,))):
            for variant in VARIANTS if n <= top else ("none",):
                LP.remove_light_portals()
                if rects[variant]:
                    LP.build_light_portals(scene, rects[variant])
                img, sec, cpu = S.render(scene, n, seed=rep)
                raw = S.rmse(img, ref)
                err = float(np.sqrt(max(raw ** 2 - ref_var, 0.0)))
                writer.writerow([name, world, rep, variant, n, f"{sec:.3f}", f"{cpu:.3f}", f"{err:.6f}", f"{raw:.6f}"])
                print(f"  rep {rep} {variant:7s} {n:4d} spp {sec:6.2f} s (cpu {cpu:6.2f}) rmse {err:.5f}", flush=True)
                if rep == 0 and n == 16:  # every case's counts hold 16
                    shots[variant] = img
    info["load_after"] = os.getloadavg()[0]
    return shots, info


def curve(rows, case, rep, variant, col="cpu_seconds"):
    """(samples, seconds, rmse) of one variant and repeat, by samples."""
    pts = sorted((int(r["samples"]), float(r[col]), float(r["rmse"])) for r in rows
                 if (r["scene"], r["world"]) == case and int(r["repeat"]) == rep and r["variant"] == variant)
    return np.array(pts, float).reshape(-1, 3)


def equal_time(base, other):
    """RMSE(base) / RMSE(other) at each of other's times within base's, log-log interpolation of base."""
    keep = (other[:, 1] >= base[:, 1].min()) & (other[:, 1] <= base[:, 1].max())
    return np.exp(np.interp(np.log(other[keep, 1]), np.log(base[:, 1]), np.log(base[:, 2]))
                  - np.log(other[keep, 2]))


def long_render(base, other):
    """The equal-time ratio once the fixed cost is paid off: per-sample CPU cost (slope of seconds
    against samples) and MSE x samples (mean over the two largest common counts) of each."""
    common = sorted(set(base[:, 0]) & set(other[:, 0]))[-2:]

    def fit(c):
        slope, fixed = np.polyfit(c[:, 0], c[:, 1], 1)
        k = np.mean([c[c[:, 0] == n, 2][0] ** 2 * n for n in common])
        return slope, fixed, k
    (s0, f0, k0), (s1, f1, k1) = fit(base), fit(other)
    return {"cost_per_sample_ratio": s1 / s0, "fixed_cpu_seconds": f1, "fixed_cpu_seconds_none": f0,
            "equal_time_long": float(np.sqrt(k0 * s0 / (k1 * s1)))}


def summarize(rows, case, repeats, col="cpu_seconds"):
    """Per portal variant: equal-sample and equal-time ratios over no portals, per repeat."""
    out = {}
    for other in ("product", "hand"):
        per = []
        for rep in range(repeats):
            base, o = curve(rows, case, rep, "none", col), curve(rows, case, rep, other, col)
            same = np.array([base[base[:, 0] == n, 2][0] / e for n, _, e in o])
            hand = curve(rows, case, rep, "hand", col)[:, 2]
            per.append({"equal_samples": same.round(3).tolist(), "samples": o[:, 0].astype(int).tolist(),
                        "over_hand": (o[:, 2] / hand).round(3).tolist(),
                        "equal_time": equal_time(base, o).round(3).tolist(),
                        **{k: round(float(v), 3) for k, v in long_render(base, o).items()}})
        out[other] = per
    return out


def refusals():
    """The operator where portals cannot help: a closed room with a lamp; a room with a black world."""
    out = {}
    closed = samples.ajar_door()
    for label, sample, world in (("closed room, lamp inside, white sky", closed, "uniform"),
                                 ("daylit room, lamp inside, black world", sd.daylit(), "black")):
        scene = S.build(sample, world=world, lamp=True)
        before = sorted(o.name for o in bpy.data.objects)
        try:
            LP.make_light_portals(bpy.context, scene)
            out[label] = {"refused": False}
        except ValueError as exc:
            out[label] = {"refused": True, "message": str(exc)}
        out[label]["objects_unchanged"] = before == sorted(o.name for o in bpy.data.objects)
    return out


def tonemap(img, exposure=1.0):
    return (np.clip(img * exposure, 0, 1) ** (1 / 2.2) * 255).astype(np.uint8)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    ap.add_argument("--full", action="store_true", help="7 sample counts to 256, 3 repeats, a 2048-sample reference")
    ap.add_argument("--quick", action="store_true", help="one case, two sample counts, one repeat (a smoke run)")
    ap.add_argument("--case", action="append", metavar="SCENE/WORLD", help="run only these cases (repeatable)")
    args = ap.parse_args(argv)
    run = dict(RUNS["full" if args.full else "default"])
    if args.quick:
        run.update(samples=(4, 16), repeats=1, reference=64, case_samples={}, case_none={})
    cases = CASES[:1] if args.quick else CASES
    if args.case:
        cases = tuple(tuple(c.split("/")) for c in args.case)
        unknown = [c for c in cases if c not in CASES]
        if unknown:
            ap.error(f"unknown case(s) {unknown}; choose from {['/'.join(c) for c in CASES]}")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "light_portals.csv")
    strips, infos, start = [], {}, time.perf_counter()
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for name, world in cases:
            shots, info = run_case(name, world, run, w)
            infos[f"{name}/{world}"] = info
            exposure = 0.3 / max(float(np.median(shots["reference"])), 1e-6)  # the sky texture is dim
            strips.append(np.concatenate([tonemap(shots[k], exposure) for k in ("none", "product", "hand",
                                                                                 "reference")], 1))
            f.flush()
    with open(path) as f:
        rows = list(csv.DictReader(f))
    picture.write_png(os.path.join(args.out, "light_portals_renders.png"), np.concatenate(strips, 0))
    summary = {"run": {**run, "size": [96, 72], "threads": 1, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                       "seconds": round(time.perf_counter() - start), "cores": os.cpu_count()},
               "refusals": refusals(), "cases": {}}
    for name, world in cases:
        key = f"{name}/{world}"
        summary["cases"][key] = {**infos[key], "cpu": summarize(rows, (name, world), run["repeats"]),
                                 "wall": summarize(rows, (name, world), run["repeats"], "seconds")}
        for other, per in summary["cases"][key]["cpu"].items():
            print(f"{key} none/{other}: equal samples {[p['equal_samples'] for p in per]}, equal CPU time "
                  f"{[p['equal_time'] for p in per]}, long renders {[p['equal_time_long'] for p in per]}")
    with open(os.path.join(args.out, "light_portals_summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(json.dumps(summary["refusals"], indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
