"""Speed against accuracy: sweep the grid resolution on every sample scene and the shared real scenes.

    python bench/sweep.py [--resolutions 32 48 64 ...] [--scenes ajar_door ...] [--out docs]

Writes ``docs/sweep.csv`` (one row per scene and resolution) and ``docs/sweep_*.png`` (total
time against each accuracy measure). Columns:

- ``t_voxelize, t_distance, t_opening, t_labels, t_portals, t_sample, t_trace`` seconds per
  stage; ``t_total`` voxelize + analysis; ``peak_mb`` peak traced memory of voxelize + analyze.
- ``merge``: the region hierarchy's level (``--merge``; the product's default, 0 = the paper).
- ``regions, portals, reassigned_voxels, detached_parts``: the analysis' counts.
- ``door_drift_m``, ``door_area_change``: the portal(s) in the scene's main passage (sample
  scenes) or the largest portal between large regions (real scenes), against the finest grid:
  world distance between centroids, and |area / finest area - 1|.
- ``stability``: region matching with the previous (coarser) resolution: on the coarse grid's
  empty voxel centres, the volume share of each region that falls in its best-matching region
  on the other grid, averaged both ways (1 = the same partition).
- ``portal_exit, portal_reach, local_exit, local_reach``: rates of 256 rays from the scene's
  claim origin (sample scenes, toward the claim target) or from the deepest point of the largest
  region (real scenes, reach = exit there).
- ``leak``: share of empty voxels 6-connected to the grid's border (outside air: > 0 on open or
  leaking meshes, where the "inside" is not closed at that resolution).
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
import tracemalloc

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import core  # noqa: E402
from core.rays import routes  # noqa: E402
from core.scenes import samples  # noqa: E402
from core.scenes.obj import read_obj  # noqa: E402
from tests.core.scenes import scenes_dir  # noqa: E402

SCENES_DIR = str(scenes_dir() or "../shared/scenes")  # shared/ beside the checkout
REAL = ("cornell_box", "sponza_crytek_lowpoly", "oa_rpg3dm2")
# sample scene -> (claim origin, claim target, passage whose portals are tracked)
SAMPLE_CASES = {
    "ajar_door": ("back_room", "main_room", "doorway"),
    "corridor": ("corridor", "hall", "exit_2"),
    "church": ("south_aisle", "chapel", "chapel_arch"),
}
RAYS = 256


def load(name):
    if name in samples.SAMPLE_NAMES:
        s = samples.sample_scene(name)
        return s.vertices, s.triangles, s, True
    v, t, _ = read_obj(os.path.join(SCENES_DIR, name, f"{name}.obj"))
    return v, t, None, False


def passage_portals(res, grid, box):
    """Indices of portals with a face centre inside ``box`` (grown by one voxel)."""
    lo, hi = np.asarray(box[0]) - grid.voxel_size, np.asarray(box[1]) + grid.voxel_size
    out = []
    for i, p in enumerate(res.portals):
        c, _, _ = routes.portal_faces_world(p, grid)
        if np.any(np.all((c > lo) & (c < hi), axis=1)):
            out.append(i)
    return out


def union_geometry(res, grid, idx):
    """Centroid (world) and area (world units^2) of the union of portals ``idx``."""
    if not idx:
        return np.full(3, np.nan), 0.0
    c = np.concatenate([routes.portal_faces_world(res.portals[i], grid)[0] for i in idx])
    a = np.concatenate([routes.portal_faces_world(res.portals[i], grid)[2] for i in idx])
    return (c * a[:, None]).sum(0) / a.sum(), float(a.sum())


def major_portal(res, grid):
    """The largest portal between two regions that each hold >= 1% of the empty space."""
    total = sum(r.voxel_count for r in res.regions)
    big = {r.label for r in res.regions if r.voxel_count >= 0.01 * total}
    cand = [(p.area, i) for i, p in enumerate(res.portals) if set(p.regions) <= big]
    return [max(cand)[1]] if cand else []


def deepest_point(res, grid):
    """World centre of the voxel of largest distance in the largest region."""
    big = max(res.regions, key=lambda r: r.voxel_count).label
    d = np.where(res.labels == big, res.distance, 0)
    ijk = np.unravel_index(int(np.argmax(d)), d.shape)
    return grid.to_world(np.array(ijk))


def stability(prev, cur):
    """Volume-weighted best-match share of regions between two grids, averaged both ways."""
    (g0, r0), (g1, r1) = prev, cur
    ijk = np.argwhere(~g0.solid)
    if len(ijk) > 300_000:
        ijk = ijk[np.random.default_rng(0).choice(len(ijk), 300_000, replace=False)]
    pts = g0.to_world(ijk)
    j = np.floor((pts - np.asarray(g1.origin)) / g1.voxel_size).astype(np.int64)
    ok = np.all((j >= 0) & (j < g1.solid.shape), axis=1)
    a = r0.labels[tuple(ijk[ok].T)]
    b = r1.labels[tuple(j[ok].T)]
    keep = (a > 0) & (b > 0)
    a, b = a[keep].astype(np.int64), b[keep].astype(np.int64)
    if not len(a):
        return float("nan")
    key = a * (int(b.max()) + 1) + b
    _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    pa, pb = np.unique(key) // (int(b.max()) + 1), np.unique(key) % (int(b.max()) + 1)

    def purity(x):
        best = {}
        for lab, c in zip(x, cnt):
            best[lab] = max(best.get(lab, 0), c)
        return sum(best.values()) / len(a)

    return 0.5 * (purity(pa) + purity(pb))


def rates(res, grid, scene, s, is_sample, name):
    if is_sample:
        o_name, t_name, _ = SAMPLE_CASES[name]
        o, tgt = s.points[o_name], s.points[t_name]
        area = s.areas[t_name]
        aim = tgt
    else:
        o, area, aim = deepest_point(res, grid), None, None
    out = {}
    t = time.perf_counter()
    for strat in ("local", "portal"):
        try:
            r = (core.sample_portal_rays(res, o, RAYS, aim=aim, visibility=False, seed=0)  # every face
                 if strat == "portal" else core.sample_local_rays(res, o, RAYS, seed=0))
        except ValueError as e:
            out[f"{strat}_exit"] = out[f"{strat}_reach"] = float("nan")
            out["note"] = (out.get("note", "") + f" {strat}: {e}").strip()
            continue
        t_s = time.perf_counter()
        oc = core.trace_outcomes(res, scene, r)
        out["t_trace"] = out.get("t_trace", 0.0) + time.perf_counter() - t_s
        out[f"{strat}_exit"] = oc.exit_rate
        out[f"{strat}_reach"] = (float(core.reaches_box(r, oc, *area).mean()) if area is not None
                                 else oc.exit_rate)
    out["t_sample"] = time.perf_counter() - t - out.get("t_trace", 0.0)
    return out


def run(name, resolutions, merge=core.DEFAULT_MERGE):
    v, t, s, is_sample = load(name)
    scene = core.RayScene(v, t)
    rows, kept = [], []
    for n in resolutions:
        tracemalloc.start()
        t0 = time.perf_counter()
        try:
            grid = core.voxelize(v, t, resolution=n, fill=is_sample)
        except ValueError as e:
            tracemalloc.stop()
            print(f"  {name} @ {n}: {e}", flush=True)
            break
        t_vox = time.perf_counter() - t0
        res = core.analyze(grid, merge=merge)
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        sec = res.stats["seconds"]
        row = dict(scene=name, resolution=n, merge=merge, shape="x".join(map(str, grid.solid.shape)),
                   voxel_size=float(grid.voxel_size), t_voxelize=t_vox, **{f"t_{k}": sec[k] for k in sec},
                   t_total=t_vox + sum(sec.values()), peak_mb=peak, regions=res.stats["regions"],
                   portals=res.stats["portals"], reassigned_voxels=res.stats["reassigned_voxels"],
                   detached_parts=res.stats["detached_parts"], leak=core.leak_report(grid)["outside_share"], note="")
        row.update(rates(res, grid, scene, s, is_sample, name))
        if is_sample:
            idx = passage_portals(res, grid, s.passages[SAMPLE_CASES[name][2]])
        else:
            idx = major_portal(res, grid)
        row["_door"] = union_geometry(res, grid, idx)
        row["stability"] = stability(kept[-1], (grid, res)) if kept else float("nan")
        kept = [(grid, res)]
        rows.append(row)
        print(f"  {name} @ {n}: {row['shape']} {row['t_total']:.2f}s {row['peak_mb']:.0f}MB "
              f"{row['regions']} regions {row['portals']} portals, portal reach {row.get('portal_reach', float('nan')):.2f}"
              f" local {row.get('local_reach', float('nan')):.2f}", flush=True)
    if rows:
        ref_c, ref_a = rows[-1]["_door"]
        if not is_sample:
            # track the finest grid's major portal: nearest portal centroid at each resolution
            pass
        for row in rows:
            c, a = row.pop("_door")
            row["door_drift_m"] = float(np.linalg.norm(c - ref_c)) if a and ref_a else float("nan")
            row["door_area_change"] = abs(a / ref_a - 1) if a and ref_a else float("nan")
    return rows


COLUMNS = ["scene", "resolution", "merge", "shape", "voxel_size", "t_voxelize", "t_distance", "t_opening", "t_labels", "t_portals", "t_total", "t_sample", "t_trace", "peak_mb", "regions", "portals", "reassigned_voxels", "detached_parts", "leak", "door_drift_m", "door_area_change", "stability", "portal_exit", "portal_reach", "local_exit", "local_reach", "note"]


def _parse(row):
    out = {}
    for k, v in row.items():
        try:
            out[k] = int(v) if k in ("resolution", "regions", "portals", "reassigned_voxels",
                                     "detached_parts") else (v if k in ("scene", "shape", "note") else float(v))
        except ValueError:
            out[k] = float("nan") if k not in ("scene", "shape", "note") else v
    return out


def _write(path, rows):
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in r.items()})


def charts(rows, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    measures = [("door_drift_m", "main passage portal: centroid drift vs finest grid (m)"),
                ("door_area_change", "main passage portal: |area / finest area - 1|"),
                ("stability", "region matching with the previous resolution"),
                ("portal_reach", "portal rays reaching the target (real scenes: exit)"),
                ("local_reach", "local rays reaching the target (real scenes: exit)")]
    files = []
    for key, title in measures:
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for name in dict.fromkeys(r["scene"] for r in rows):
            rs = [r for r in rows if r["scene"] == name and np.isfinite(float(r.get(key, np.nan)))]
            if not rs:
                continue
            x = [r["t_total"] for r in rs]
            y = [float(r[key]) for r in rs]
            ax.plot(x, y, marker="o", label=name)
            for r, xi, yi in zip(rs, x, y):
                ax.annotate(str(r["resolution"]), (xi, yi), fontsize=6, xytext=(2, 2), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_xlabel("voxelize + analyze time (s, log); labels: voxels along the longest side")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = os.path.join(out, f"sweep_{key}.png")
        fig.savefig(path, dpi=90)
        plt.close(fig)
        files.append(path)
    return files


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolutions", type=int, nargs="+", default=[32, 48, 64, 96, 128, 192, 256, 384, 512])
    ap.add_argument("--scenes", nargs="+", default=list(samples.SAMPLE_NAMES) + list(REAL))
    ap.add_argument("--out", default="docs")
    ap.add_argument("--max-voxels", type=float, default=60e6,
                    help="skip grids with more voxels than this (estimated from the bounds)")
    ap.add_argument("--merge", type=float, default=core.DEFAULT_MERGE,
                    help="region hierarchy level (0 = the paper's regions; default the product's)")
    ap.add_argument("--append", action="store_true",
                    help="keep the rows of other scenes already in the CSV")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "sweep.csv")
    rows = []
    if args.append and os.path.exists(path):
        with open(path) as fh:
            rows = [_parse(r) for r in csv.DictReader(fh) if r["scene"] not in args.scenes]
    for name in args.scenes:
        print(name, flush=True)
        res = sorted(args.resolutions)
        if args.max_voxels:
            v, _, _, _ = load(name)
            ext = v.max(0) - v.min(0)
            res = [n for n in res if np.prod(np.ceil(ext / (ext.max() / n)) + 2) <= args.max_voxels]
        rows += run(name, res, args.merge)
        _write(path, rows)     # after each scene, so an interrupted sweep keeps what it measured
    print(path)
    for f in charts(rows, args.out):
        print(f)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
