"""Mitsuba 3: ``path`` against the portal-guided ``portalpath``, RMSE at equal time.

    .venv/bin/python bench/render_portals.py [--quick] [--cycles] [--scenes ...] [--target passage faces]
                                             [--out out/bench]

``--quick`` (make bench): 48 x 36 px, two budgets, the pendant door, the house and the Cornell room,
the passage target only.

Scenes: the Ajar Door sample (the only light, a 0.4 m square, in the back room; the camera in the
main room; the door open 20 degrees, a gap of about 0.34 m), the same lit from behind the leaf
(``ajar_door_pendant``) and by an uplighter, the Corridor (its lamp in the hall beyond three narrow
exits), the House (one lamp upstairs, two portals from the camera's hall), and two controls where
the portals should not matter: the ajar door seen from the lit back room, and a closed
Cornell-like room. Each integrator renders at several spp budgets; its time per sample is
measured first (after a warm-up render that compiles the kernel), and every budget's spp is the
budget divided by it, so both integrators get the same seconds. RMSE is against a long ``path``
reference (two halves of different seeds, its own noise taken out: RMSE^2 - var(reference)), over
``--repeat`` seeds per point. The ratio is path's RMSE over portalpath's, scaled to exactly equal
time (RMSE^2 x seconds is constant for an unbiased estimator), the seconds being spp x the
calibrated seconds per spp (on a loaded machine a single render's wall time swings by 2x or more;
each render's own time is printed beside). Prints the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import core  # noqa: E402
from core.render import mitsuba as opm  # noqa: E402
from core.render import scene as osc  # noqa: E402
from core.render.portals import PortalData  # noqa: E402
from core.scenes.samples import box, sample_scene  # noqa: E402


def cornell():
    """A closed 3 x 3 x 3 m room with two blocks and a ceiling light: one region, no portal."""
    t = 0.2
    slabs = [((-t, -t, -t), (3 + t, 3 + t, 0)), ((-t, -t, 3), (3 + t, 3 + t, 3 + t)), ((-t, -t, 0), (3 + t, 0, 3)),
             ((-t, 3, 0), (3 + t, 3 + t, 3)), ((-t, 0, 0), (0, 3, 3)), ((3, 0, 0), (3 + t, 3, 3)),
             ((0.6, 1.4, 0), (1.4, 2.2, 1.6)), ((1.8, 0.6, 0), (2.5, 1.3, 0.8))]
    parts = []
    for i, (lo, hi) in enumerate(slabs):
        v, tri = box(lo, hi)
        colour = (0.6, 0.1, 0.1) if i == 4 else (0.1, 0.6, 0.1) if i == 5 else osc.GREY
        parts.append((f"slab{i}", v, tri, colour))
    light = {"type": "square", "centre": (1.5, 1.5, 2.98), "size": 0.6, "radiance": 15.0}
    return parts, (1.5, 0.25, 1.5), (1.5, 3.0, 1.2), [light]


def scenes():
    """name -> (parts, camera, target, lights)."""
    s = sample_scene("ajar_door")
    parts = [(p.name, p.vertices, p.triangles, osc.GREY) for p in s.parts]
    light = [{"type": "square", "centre": s.light, "size": 0.4, "radiance": 400.0}]
    back = s.points["back_room"]
    up = [dict(light[0], down=False, radiance=400.0)]
    # Veach's ajar door: the lamp hangs behind the leaf on the hinge side, below the lintel, so
    # no light goes straight through the gap; the main room is lit by light that bounced first
    pendant = [{"type": "square", "centre": (1.8, 7.9, 1.95), "size": 0.6, "radiance": 60.0}]
    return {"ajar_door": (parts, s.camera, s.camera_target, light),
            "ajar_door_pendant": (parts, s.camera, s.camera_target, pendant),
            "ajar_door_uplight": (parts, s.camera, s.camera_target, up),
            "ajar_door_lit_room": (parts, back + np.array([0.0, 1.6, 0.2]), s.points["back_room_behind_door"], light),
            "cornell": cornell(),
            "corridor": corridor_scene(),
            "house": house_scene()}


QUICK_SCENES = ("ajar_door_pendant", "house", "cornell")


def corridor_scene():
    """The Corridor sample seen from inside the corridor; the lamp in the hall beyond its three
    narrow exits."""
    s = sample_scene("corridor")
    parts = [(p.name, p.vertices, p.triangles, osc.GREY) for p in s.parts]
    return parts, s.camera, s.camera_target, [{"type": "square", "centre": s.light, "size": 0.4, "radiance": 400.0}]


def house_scene():
    """The House sample: the camera in the ground-floor hall looking at the stairs, one lamp in
    the first bedroom upstairs (its door ajar onto the landing, then the stair well, then the hall)."""
    from core.scenes.house import house
    s = house()
    parts = [(p.name, p.vertices, p.triangles, osc.GREY) for p in s.parts]
    return parts, s.camera, s.camera_target, [{"type": "square", "centre": s.light, "size": 0.4, "radiance": 400.0}]


def opm_data(ex):
    return PortalData.from_extraction(ex)


def extraction_of(parts, resolution):
    v, t, base = [], [], 0
    for _, pv, pt, _ in parts:
        v.append(pv)
        t.append(pt + base)
        base += len(pv)
    return core.extract(np.concatenate(v), np.concatenate(t), core.Settings(resolution=resolution))


def timed(mi, scene, integrator, spp, seed):
    t = time.perf_counter()
    img = np.array(mi.render(scene, integrator=integrator, spp=int(spp), seed=int(seed)), np.float64)
    return img, time.perf_counter() - t


def reference(mi, scene, spp, chunk=1024):
    """Two independent halves of a long path render: their mean and the mean's per-pixel variance."""
    path = mi.load_dict({"type": "path", "max_depth": 8})
    halves = []
    for h in range(2):
        n = max(1, spp // 2 // chunk)
        halves.append(np.mean([timed(mi, scene, path, chunk, 10_000 + 1000 * h + i)[0] for i in range(n)], axis=0))
    a, b = halves
    return (a + b) / 2, np.mean((a - b) ** 2, axis=-1) / 4


def seconds_per_spp(mi, scene, integs, spp=32, rounds=4):
    """Seconds per spp of each integrator: the best of ``rounds`` renders, taken in turns so that a
    change in the machine's load hits every integrator alike (a first render compiles)."""
    for integ in integs.values():
        timed(mi, scene, integ, spp, 1)
    best = {k: np.inf for k in integs}
    for i in range(rounds):
        for k, integ in integs.items():
            best[k] = min(best[k], timed(mi, scene, integ, spp, 2 + i)[1] / spp)
    return best


def first_hit_regions(mi, scene, data, camera):
    """The region of each pixel's first hit, looked up as the integrator does."""
    aov = mi.load_dict({"type": "aov", "aovs": "pp:position,nn:geo_normal"})
    img = np.array(mi.render(scene, integrator=aov, spp=1, seed=0), np.float64)
    p, n = img[..., -6:-3].reshape(-1, 3), img[..., -3:].reshape(-1, 3)
    n = n * np.sign(np.sum(n * (np.asarray(camera) - p), axis=1, keepdims=True))
    back = p - np.asarray(camera, np.float64)
    dist = np.linalg.norm(back, axis=1)
    inc = back / np.maximum(dist, 1e-12)[:, None]
    return data.region_at(p, n, inc, dist).reshape(img.shape[:2])


def light_points(lights):
    return [light.get("centre", light.get("position")) for light in lights if light["type"] in ("square", "point")]


def measure(mi, scene, integ, ref, refs, budgets, repeat, tps):
    """RMSE (less the reference's own noise) over the image and over ``refs["mask"]``, per budget."""
    rows = []
    for b in budgets:
        spp = max(1, int(round(b / tps)))
        timed(mi, scene, integ, spp, 7)  # a new sample count may compile a new kernel
        runs = [timed(mi, scene, integ, spp, 100 + 17 * r + spp) for r in range(repeat)]
        err = [np.mean((img - ref) ** 2, axis=-1) - refs["var"] for img, _ in runs]
        rel = float(np.mean([np.mean(e / refs["rel_den"]) for e in err]))
        lamp = float(np.mean([e[refs["lamp"]].sum() / max(e.sum(), 1e-30) for e in err])) if refs["lamp"].any() else 0.0
        mse = max(float(np.mean(err)), 1e-30)
        mse_main = max(float(np.mean([e[refs["mask"]].mean() for e in err])), 1e-30)
        rows.append({"budget_s": b, "spp": spp, "seconds": float(np.mean([s for _, s in runs])), "mse": mse,
                     "rmse": float(np.sqrt(mse)), "mse_main": mse_main, "rmse_main": float(np.sqrt(mse_main)),
                     "relmse": max(rel, 1e-30), "lamp_share": lamp})
    return rows


def run_scene(mi, name, spec, args):
    parts, camera, target, lights = spec
    ex = extraction_of(parts, args.resolution)
    scene = mi.load_dict(osc.scene_dict(parts, camera, target, lights, size=args.size))
    ref, ref_var = reference(mi, scene, args.ref_spp)
    lum = ref.mean(axis=-1)
    data = opm_data(ex)
    regions = first_hit_regions(mi, scene, data, camera)
    refs = {"var": ref_var, "mask": regions == data.region_at([camera])[0],
            "lamp": np.isin(regions, sorted(data.emitter_regions(light_points(lights)))),
            "rel_den": lum ** 2 + (0.1 * lum.mean()) ** 2}
    out = {"scene": name, "regions": len(ex.regions), "portals": len(ex.portals), "ref_spp": args.ref_spp,
           "ref_mean": float(ref.mean()), "ref_rmse": float(np.sqrt(ref_var.mean())),
           "main_pixels": float(refs["mask"].mean()), "lamp_pixels": float(refs["lamp"].mean())}
    integs = {"path": mi.load_dict({"type": "path", "max_depth": 8})}
    for a in args.alpha:
        for target in args.target:
            integs[f"portalpath {target} a={a}"] = opm.integrator(ex, alpha=a, max_depth=8, target=target,
                                                                 margin=args.margin)
    tpss = seconds_per_spp(mi, scene, integs)
    for key, integ in integs.items():
        tps = tpss[key]
        out[key] = {"seconds_per_spp": tps, "us_per_sample": tps / (args.size[0] * args.size[1]) * 1e6,
                    "rows": measure(mi, scene, integ, ref, refs, args.budgets, args.repeat, tps)}
    return ratios(out)


def ratios(out):
    """path/portalpath RMSE at equal calibrated time (image, camera's region) and at equal spp."""
    tp = out["path"]["seconds_per_spp"]
    for key, r in out.items():
        if not isinstance(r, dict) or key == "path":
            continue
        tq = r["seconds_per_spp"]
        pairs = list(zip(out["path"]["rows"], r["rows"]))
        for m in ("mse", "mse_main", "relmse"):
            r["ratio_" + m] = [float(np.sqrt(p[m] * p["spp"] * tp / (q[m] * q["spp"] * tq))) for p, q in pairs]
        r["ratio_equal_spp"] = [float(np.sqrt(p["mse"] * p["spp"] / (q["mse"] * q["spp"]))) for p, q in pairs]
    # what portals hardly touch: path's squared error on the pixels that see the lamp's own region,
    # where portalpath samples no portal at the first vertex (only deeper vertices that wander into
    # other regions are guided); were it left as it is and the rest brought to zero, the RMSE ratio
    # at equal samples would be 1/sqrt(share)
    share = [max(1e-9, row["lamp_share"]) for row in out["path"]["rows"]]
    out["path"]["lamp_share"] = [float(x) for x in share]
    out["path"]["bound_equal_spp"] = [float(1 / np.sqrt(x)) for x in share]
    return out


def report(res):
    print(f"\n{res['scene']}: {res['regions']} regions, {res['portals']} portals; reference {res['ref_spp']} spp "
          f"(mean {res['ref_mean']:.4g}, its own RMSE {res['ref_rmse']:.2g}); {100 * res['main_pixels']:.0f}% of "
          "the pixels see the camera's region")
    if res["lamp_pixels"] == 0:
        print("  no pixel sees the lamp's region")
    else:
        print(f"  {100 * res['lamp_pixels']:.0f}% of the pixels see the lamp's region; they hold a share "
              + ", ".join(f"{x:.2f}" for x in res["path"]["lamp_share"]) + " of path's squared error (portals "
              "leaving them as they are and the rest noiseless: "
              + ", ".join(f"{x:.2f}" for x in res["path"]["bound_equal_spp"]) + "x at equal spp on the image)")
    for key, r in res.items():
        if not isinstance(r, dict):
            continue
        cells = "  ".join(f"{row['budget_s']:g}s: {row['spp']} spp {row['seconds']:.2f}s RMSE {row['rmse']:.3g} "
                          f"(camera's region {row['rmse_main']:.3g})" for row in r["rows"])
        print(f"  {key:18s} {r['us_per_sample']:.2f} us/sample  {cells}")
        if "ratio_mse" in r:
            print(f"  {'':18s} path/portalpath RMSE at equal time: image "
                  + ", ".join(f"{x:.2f}" for x in r["ratio_mse"]) + "; camera's region "
                  + ", ".join(f"{x:.2f}" for x in r["ratio_mse_main"]) + "; relative MSE "
                  + ", ".join(f"{x:.2f}" for x in r["ratio_relmse"]) + "; at equal spp: image "
                  + ", ".join(f"{x:.2f}" for x in r["ratio_equal_spp"]))


def markdown(results, load) -> str:
    """The docs' table: one row per scene and portalpath variant."""
    lines = [f"Load average at the start {load[0]:.2f} (1 min) / {load[1]:.2f} (5 min) on {os.cpu_count()} cores.", "",
             "| scene (portalpath) | portals | path µs/sample | portalpath µs/sample | budgets (s) | RMSE path/portalpath "
             "at equal time: image | same, camera's region | relative RMSE, image | at equal spp: image | "
             "path's error on the lamp's region |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for res in results:
        for key, r in res.items():
            if not isinstance(r, dict) or "ratio_mse" not in r:
                continue
            f = lambda xs: ", ".join(f"{x:.2f}" for x in xs)
            budgets = ", ".join(f"{row['budget_s']:g}" for row in r["rows"])
            lines.append(f"| {res['scene']} ({' '.join(key.split()[1:])}) | {res['portals']} | "
                         f"{res['path']['us_per_sample']:.2f} | "
                         f"{r['us_per_sample']:.2f} | {budgets} | {f(r['ratio_mse'])} | {f(r['ratio_mse_main'])} | "
                         f"{f(r.get('ratio_relmse', []))} | "
                         f"{f(r['ratio_equal_spp'])} | {f(res['path'].get('lamp_share', []))} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small image, short budgets (make bench)")
    ap.add_argument("--out", default=None, help="write render_portals.json here")
    ap.add_argument("--alpha", type=float, nargs="+", default=None)
    ap.add_argument("--repeat", type=int, default=None)
    ap.add_argument("--target", nargs="+", default=None, choices=["passage", "faces"],
                    help="what portalpath samples: the passage boxes, the portal faces (default both; --quick: "
                         "the passage)")
    ap.add_argument("--margin", type=float, default=4.0, help="passage box margin, voxels")
    ap.add_argument("--size", type=int, nargs=2, default=None, help="image size (default 64 48; --quick 48 36)")
    ap.add_argument("--scenes", nargs="+", default=None)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--cycles", action="store_true",
                    help="also run bench/render_cycles_guiding.py (Cycles with and without path guiding) on the "
                         "same scenes and print both gains in one table")
    ap.add_argument("--table", default=None, help="print the docs' table of a render_portals.json and stop")
    args = ap.parse_args(argv)
    if args.table:
        with open(args.table, encoding="utf-8") as f:
            saved = json.load(f)
        results = [ratios(r) for r in saved["results"]]
        print(markdown(results, saved["load_start"]))
        beside = os.path.join(os.path.dirname(os.path.abspath(args.table)), "render_cycles_guiding.json")
        if os.path.exists(beside):  # a Cycles run written to the same folder
            with open(beside, encoding="utf-8") as f:
                print("\n" + side_by_side(results, json.load(f)["results"]))
        return
    args.size = tuple(args.size) if args.size else ((48, 36) if args.quick else (64, 48))
    args.budgets = [0.25, 1.0] if args.quick else [0.5, 1.0, 2.0, 4.0]
    args.ref_spp = 4096 if args.quick else 16384
    args.repeat = args.repeat or (2 if args.quick else 3)
    args.alpha = args.alpha or [0.3]
    args.target = args.target or (["passage"] if args.quick else ["passage", "faces"])
    if args.quick and not args.scenes:  # make bench: Veach's door, the house and a control, in about a minute
        args.scenes = QUICK_SCENES
    args.resolution = 64
    mi = opm.register(threads=args.threads)
    load0 = os.getloadavg()
    print(f"Mitsuba {mi.__version__} {mi.variant()}, {args.threads} threads, {args.size[0]}x{args.size[1]} px; "
          f"load {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} (1, 5, 15 min) on {os.cpu_count()} cores")
    results = []
    for name, spec in scenes().items():
        if args.scenes and name not in args.scenes:
            continue
        results.append(run_scene(mi, name, spec, args))
        report(results[-1])
    load1 = os.getloadavg()
    print(f"\nload at the end {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}\n")
    print(markdown(results, load0))
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "render_portals.json"), "w", encoding="utf-8") as f:
            json.dump({"load_start": load0, "load_end": load1, "size": args.size, "results": results}, f, indent=1)
    if args.cycles:
        out = args.out or os.path.join(ROOT, "out", "bench")
        cmd = [sys.executable, os.path.join(ROOT, "bench", "render_cycles_guiding.py"), "--out", out,
               "--size", *map(str, args.size), "--scenes", *[r["scene"] for r in results]] + (
            ["--quick"] if args.quick else [])
        subprocess.run(cmd, check=True)  # a process of its own: bpy and Mitsuba each bring an LLVM
        with open(os.path.join(out, "render_cycles_guiding.json"), encoding="utf-8") as f:
            print("\n" + side_by_side(results, json.load(f)["results"]))


def side_by_side(results, cycles) -> str:
    """One table: portalpath's gain over path and Cycles guiding's over plain Cycles, at equal time."""
    by_scene = {c["scene"]: c for c in cycles}
    lines = ["| scene | portalpath (passage) / path, RMSE at equal time over the budgets | Cycles guiding / plain, "
             "RMSE at equal time over the sample counts | the same, at equal samples |", "| --- | --- | --- | --- |"]
    f = lambda xs: ", ".join(f"{x:.2f}" for x in xs)
    for res in results:
        key = next((k for k in res if k.startswith("portalpath passage")), None)
        c = by_scene.get(res["scene"])
        if key is None or c is None:
            continue
        lines.append(f"| {res['scene']} | {f(res[key]['ratio_mse'])} | {f(c['ratio_equal_time'])} | "
                     f"{f(c['ratio_equal_spp'])} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
