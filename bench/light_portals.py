"""Cycles light portals made from the openings, measured at equal samples and at equal time.

    .venv/bin/python bench/light_portals.py [--quick] [--repeats 2] [--out docs]
    .venv/bin/python bench/light_portals_chart.py                # the charts (matplotlib; make bench installs it)

Scenes (``core.sample_daylit``): the daylit interior (three windows, an open door, a back room
behind a door ajar) under a uniform white sky and under a Sky Texture, and the Ajar Door with a
window in the back room. Variants: no portals, the product's light portals
(``openportals_addon.light_portals.make_light_portals``), and hand-placed portals from the
generator's exact rectangles. Cycles CPU, one thread, fixed seeds, denoising and adaptive
sampling off, 96 x 72 pixels. RMSE is against a long reference render (1024 samples, hand portals, two
threads). Writes ``docs/light_portals.csv``, ``docs/light_portals_renders.png`` and
``docs/light_portals_refusals.json``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time

import bpy  # noqa: F401  (before the add-on modules)
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from openportals.openportals_addon import light_portals as LP  # noqa: E402

from bench import light_portals_scene as S  # noqa: E402  (loads the extension as the package openportals)
from core.io import picture  # noqa: E402
from core.scenes import daylit as sd  # noqa: E402
from core.scenes import samples  # noqa: E402

CASES = (("daylit", "uniform"), ("daylit", "sky"), ("ajar_door_to_sky", "uniform"))
VARIANTS = ("none", "product", "hand")
SAMPLES = (4, 8, 16, 32, 64, 128)


def hand_rectangles(sample):
    return [sd.passage_rectangle(sample, n) for n in sd.EXTERIOR[sample.name]]


def run_case(name, world, args, writer):
    """Reference, then every sample count with the three variants in turn (load drift hits all)."""
    sample = sd.daylit_scene(name)
    scene = S.build(sample, world=world)
    S.render(scene, 4)  # warm-up: the first render of a process loads the kernels
    t = time.perf_counter()
    found, _ = LP.find_openings(bpy.context, scene)
    info = {"find_seconds": round(time.perf_counter() - t, 3), "openings": len(found.exterior),
            "expected": len(sd.EXTERIOR[name]), "interior_openings": len(found.interior)}
    rects = {"none": [], "product": list(found.exterior), "hand": hand_rectangles(sample)}
    LP.build_light_portals(scene, rects["hand"])
    ref, ref_s, _ = S.render(scene, args.reference, threads=2, seed=1000)
    print(f"{name}/{world}: reference {args.reference} samples in {ref_s:.1f} s; {info}", flush=True)
    shots = {"reference": ref}
    for rep in range(args.repeats):
        for n in args.samples:
            for variant in VARIANTS:
                LP.remove_light_portals()
                if rects[variant]:
                    LP.build_light_portals(scene, rects[variant])
                img, sec, cpu = S.render(scene, n, seed=rep)
                err = S.rmse(img, ref)
                writer.writerow([name, world, rep, variant, n, f"{sec:.3f}", f"{cpu:.3f}", f"{err:.5f}"])
                print(f"  rep {rep} {variant:7s} {n:3d} spp {sec:6.2f} s (cpu {cpu:6.2f}) rmse {err:.4f}",
                      flush=True)
                if rep == 0 and n == 16:
                    shots[variant] = img
    return shots, info


def equal_time(rows, case, world, base, other, col=5):
    """RMSE ratio base/other at other's times (column ``col``: 5 wall, 6 CPU seconds), log-log
    interpolation of base's curve, per repeat."""
    out = []
    for rep in sorted({r[2] for r in rows}):
        def curve(v):
            c = sorted((float(r[col]), float(r[7])) for r in rows if r[:3] == [case, world, rep] and r[3] == v)
            return np.log([x for x, _ in c]), np.log([y for _, y in c])
        bt, be = curve(base)
        ot, oe = curve(other)
        keep = (ot >= bt.min()) & (ot <= bt.max())
        ratios = np.exp(np.interp(ot[keep], bt, be) - oe[keep])
        out.append(ratios.tolist())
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
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--reference", type=int, default=1024)
    ap.add_argument("--quick", action="store_true", help="one case, two sample counts (a smoke run)")
    args = ap.parse_args(argv)
    args.samples = (4, 16) if args.quick else SAMPLES
    cases = CASES[:1] if args.quick else CASES
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "light_portals.csv")
    rows, strips, infos = [], [], {}
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "world", "repeat", "variant", "samples", "seconds", "cpu_seconds", "rmse"])
        for name, world in cases:
            shots, info = run_case(name, world, args, w)
            infos[f"{name}/{world}"] = info
            exposure = 0.3 / max(float(np.median(shots["reference"])), 1e-6)  # the sky texture is dim
            strips.append(np.concatenate([tonemap(shots[k], exposure) for k in ("none", "product", "hand",
                                                                                 "reference")], 1))
            f.flush()
    with open(path) as f:
        rows = [[r[0], r[1], int(r[2])] + r[3:] for r in list(csv.reader(f))[1:]]
    picture.write_png(os.path.join(args.out, "light_portals_renders.png"), np.concatenate(strips, 0))
    summary = {"refusals": refusals(), "product": infos, "equal_time": {},
               "machine": "2 cores shared with other jobs (loaded); renders on 1 thread"}
    for name, world in cases:
        for other in ("product", "hand"):
            for col, clock in ((5, "wall"), (6, "cpu")):
                r = equal_time(rows, name, world, "none", other, col)
                summary["equal_time"][f"{name}/{world}: none/{other}, {clock}"] = r
                print(f"{name}/{world}: RMSE(none) / RMSE({other}) at equal {clock} time, per repeat: "
                      + "; ".join(", ".join(f"{x:.2f}" for x in rep) for rep in r))
    with open(os.path.join(args.out, "light_portals_summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(json.dumps(summary["refusals"], indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
