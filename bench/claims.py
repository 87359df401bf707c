"""The paper's sampling claims on the sample scenes, as a table (Section 4, Figs. 6-9).

    python bench/claims.py [--rays 128] [--seed 0] [--scale 1.0] [--markdown]
    python bench/claims.py --reach [--resolutions 64 96 ...] [--seeds 4]   # merged regions


For each case: an origin in a region, a target area, and what local and portal-sampled rays do
when traced against the real triangles: ``exit`` = left the origin's region before hitting
geometry, ``reach`` = entered the target room (its box in ``scene.areas``) before hitting geometry;
``reach_region`` = crossed the target point's region.
:func:`run_case` is what tests/core/test_claims.py calls, at low resolution.

``--reach`` measures target-directed portal reach on the product's merged regions:
for :data:`REACH_CASES`, at every resolution that keeps the scene's narrowest passage at least
2 voxels wide, for each ``visibility`` mode of :func:`core.sample_portal_rays` (with the scene's
triangles), over seeds: ``box`` = the ray passes the target room's box before it hits geometry
(:func:`core.reaches_box`), ``region`` = its first new region is the target's, ``either``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from dataclasses import dataclass

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import core  # noqa: E402
from core.rays import routes  # noqa: E402
from core.scenes import samples  # noqa: E402


@dataclass(frozen=True)
class Case:
    name: str
    scene: str
    origin: str
    target: str
    resolution: int           # voxels along the longest side, for the report
    claim: str
    portal_kw: tuple = (("target", True),)


CASES = (
    Case("ajar_door: back room -> main room", "ajar_door", "back_room", "main_room", 112,
         "portal rays from the back room reach the main room (paper: all 128); local rays mostly do not"),
    Case("ajar_door: under the table", "ajar_door", "under_table", "main_room", 112,
         "portal rays leave the region under the table (paper: all); local rays hit the table",
         portal_kw=()),
    Case("corridor: corridor -> hall", "corridor", "corridor", "hall", 124,
         "rays through the portal toward the hall leave the corridor; local rays rarely do"),
    Case("church: nave -> south aisle", "church", "nave", "south_aisle", 136,
         "rays through the portal toward the aisle reach it; local rays rarely do (Fig. 8)"),
    Case("church: south aisle -> chapel", "church", "south_aisle", "chapel", 136,
         "rays through the portal toward the chapel reach it; local rays rarely do"),
    Case("ajar_door: behind the door (concave)", "ajar_door", "back_room_behind_door", "main_room", 112,
         "the paper's limitation: the door passage is hidden behind the door leaf"),
)

# Target-directed reach on merged regions: (scene, origin, target) named in the scene.
REACH_CASES = (("ajar_door", "back_room", "main_room"), ("corridor", "corridor", "hall"),
               ("church", "nave", "south_aisle"), ("church", "south_aisle", "chapel"))
REACH_MODES = (False, "auto", "through")

_CACHE = {}


def prepare(scene_name, resolution, merge=0.0):
    """Voxelize and analyse a sample scene once per (scene, resolution, merge). The paper's
    claims are about its regions: ``merge=0`` by default."""
    key = (scene_name, resolution, merge)
    if key not in _CACHE:
        s = samples.sample_scene(scene_name)
        t = time.perf_counter()
        grid = core.voxelize(s.vertices, s.triangles, resolution=resolution, fill=True)
        res = core.analyze(grid, merge=merge)
        _CACHE[key] = (s, grid, res, core.RayScene(s.vertices, s.triangles), time.perf_counter() - t)
    return _CACHE[key]


def run_case(case: Case, resolution=None, rays=128, seed=0, merge=0.0):
    """Rows ``{strategy, rays, exit, reach, hit_first, seconds}`` for local, portal and portal+visibility."""
    s, grid, res, scene, _ = prepare(case.scene, resolution or case.resolution, merge)
    o = s.points[case.origin]
    tgt_pt = s.points[case.target]
    goal = res.region_at(tgt_pt)
    aim = tgt_pt if dict(case.portal_kw).get("target") else None
    # the paper's portal sampling on every face (visibility=False), and on the faces seen (True)
    variants = [("local", core.sample_local_rays, {}),
                ("portal", core.sample_portal_rays, dict(aim=aim, visibility=False)),
                ("portal+visibility", core.sample_portal_rays, dict(aim=aim, visibility=True))]
    if aim is not None:
        variants.append(("portal hop 2", core.sample_portal_rays, dict(aim=core.Route(aim, hop=2), visibility=False)))
    rows = []
    for label, sample, args in variants:
        t = time.perf_counter()
        try:
            r = sample(res, o, rays, seed=seed, **args)
        except ValueError as e:
            rows.append(dict(strategy=label, rays=0, exit=float("nan"), reach=float("nan"), reach_region=float("nan"),
                             hit_first=float("nan"), seconds=time.perf_counter() - t, error=str(e)))
            continue
        ts = time.perf_counter() - t
        out = core.trace_outcomes(res, scene, r)
        reach = float(core.reaches_box(r, out, *s.areas[case.target]).mean())
        rows.append(dict(strategy=label, rays=len(r), exit=out.exit_rate, reach=reach,
                         reach_region=out.reach_rate(goal),
                         hit_first=float(out.hit_first.mean()), seconds=ts, error=""))
    return rows


def open_resolutions(scene_name, candidates, voxels=2.0):
    """The candidate resolutions (voxels along the longest side) that keep the scene's narrowest
    named passage at least ``voxels`` voxels wide."""
    s = samples.sample_scene(scene_name)
    lo, hi = s.bounds
    side = float((hi - lo).max())
    return [n for n in candidates if s.narrowest_passage * n / side >= voxels]


def target_reach(scene_name, origin, target, resolution, visibility, seeds=range(4), rays=128,
                 merge=None):
    """Reach of portal rays aimed at ``target`` from ``origin`` (names of the scene's points),
    one dict per seed: ``box``, ``region``, ``either`` (shares of the rays) and ``ms`` (sampling)."""
    merge = core.DEFAULT_MERGE if merge is None else merge
    s, _, res, scene, _ = prepare(scene_name, resolution, merge)
    o, tgt = s.points[origin], s.points[target]
    goal = res.region_at(tgt)
    out = []
    for seed in seeds:
        t = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", core.ShadowWarning)
            r = core.sample_portal_rays(res, o, rays, aim=tgt, visibility=visibility,
                                        scene=scene if visibility else None, seed=seed)
        ms = 1000 * (time.perf_counter() - t)
        hits = core.trace_outcomes(res, scene, r)
        box = core.reaches_box(r, hits, *s.areas[target])
        region = hits.first_region == goal
        out.append(dict(box=float(box.mean()), region=float(region.mean()),
                        either=float((box | region).mean()), ms=ms))
    return out


def reach_rows(resolutions, seeds=range(4), rays=128, modes=REACH_MODES):
    """Rows of the reach table: per case, open resolution and mode, min-max over the seeds."""
    rows = []
    for scene_name in dict.fromkeys(c[0] for c in REACH_CASES):
        for n in open_resolutions(scene_name, resolutions):
            for _, origin, target in (c for c in REACH_CASES if c[0] == scene_name):
                for mode in modes:
                    per = target_reach(scene_name, origin, target, n, mode, seeds, rays)
                    row = dict(case=f"{scene_name}: {origin} -> {target}", resolution=n, visibility=str(mode))
                    for k in ("box", "region", "either"):
                        row[k] = (min(p[k] for p in per), max(p[k] for p in per))
                    row["ms"] = float(np.median([p["ms"] for p in per]))
                    rows.append(row)
                    print(_reach_line(row), flush=True)
            _CACHE.clear()  # one grid at a time: a 512 grid holds about a gigabyte
    return rows


def _reach_line(row):
    cells = " | ".join(f"{row[k][0]:.2f}-{row[k][1]:.2f}" for k in ("box", "region", "either"))
    return f"| {row['case']} | {row['resolution']} | {row['visibility']} | {cells} | {row['ms']:.0f} |"


def region_summary(case: Case, resolution=None):
    s, grid, res, _, secs = prepare(case.scene, resolution or case.resolution)
    a = res.region_at(s.points[case.origin])
    b = res.region_at(s.points[case.target])
    try:
        path = routes.route(res, a, b) if a != b else [a]
    except ValueError:
        path = []
    return dict(shape=grid.shape, voxel_size=float(grid.voxel_size), regions=res.stats["regions"],
                portals=res.stats["portals"], origin_region=a, target_region=b, route=path,
                seconds=secs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rays", type=int, default=128)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scale", type=float, default=1.0, help="multiply every case's resolution")
    ap.add_argument("--markdown", action="store_true", help="print Markdown tables")
    ap.add_argument("--reach", action="store_true", help="target-directed reach on merged regions")
    ap.add_argument("--resolutions", type=int, nargs="+", default=(64, 96, 128, 192, 256, 384, 512))
    ap.add_argument("--seeds", type=int, default=4, help="with --reach: seeds 0..n-1")
    args = ap.parse_args(argv)
    if args.reach:
        print("| case | resolution | visibility | box reach | region reach | either | sampling ms |")
        print("|---|---|---|---|---|---|---|")
        reach_rows(args.resolutions, range(args.seeds), args.rays)
        return 0
    for case in CASES:
        resolution = max(8, int(round(case.resolution * args.scale)))
        info = region_summary(case, resolution)
        if not info["route"]:
            print(f"\n{case.name}: at resolution {resolution} the target cannot be reached through portals")
            continue
        rows = run_case(case, resolution, args.rays, args.seed)
        head = (f"{case.name}  grid {info['shape']} voxel {info['voxel_size']:.3f} m, "
                f"{info['regions']} regions, {info['portals']} portals, route {info['route']}")
        if args.markdown:
            print(f"\n**{case.name}** - {case.claim}. Grid {info['shape']}, voxel "
                  f"{info['voxel_size']:.3f} m, {info['regions']} regions, {info['portals']} portals; "
                  f"route origin -> target: {len(info['route']) - 1} portal(s).\n")
            print("| strategy | rays | exit rate | reach rate (room) | reach rate (region) | hit geometry first | sampling ms | note |")
            print("|---|---|---|---|---|---|---|---|")
            for r in rows:
                print(f"| {r['strategy']} | {r['rays']} | {r['exit']:.2f} | {r['reach']:.2f} | {r['reach_region']:.2f} | "
                      f"{r['hit_first']:.2f} | {1000 * r['seconds']:.1f} | {r['error']} |")
        else:
            print(f"\n{head}\n  claim: {case.claim}")
            print(f"  {'strategy':<18} {'rays':>5} {'exit':>6} {'reach':>6} {'region':>6} {'hit1st':>6} {'ms':>6}")
            for r in rows:
                print(f"  {r['strategy']:<18} {r['rays']:>5} {r['exit']:>6.2f} {r['reach']:>6.2f} "
                      f"{r['reach_region']:>6.2f} {r['hit_first']:>6.2f} {1000 * r['seconds']:>6.1f}  {r['error']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
