"""How well the light portals fit the generator's openings, over resolutions (core only, no Blender).

    .venv/bin/python bench/light_portals_fit.py [--out docs]

For each daylit sample, the issue's room, resolution and grid offset (the grid moved a fraction
of a voxel across the walls; the first offset is 0, the grid fitted to the scene's bounds): the
number of openings to the world and between rooms found against the generator's, the worst
centre or edge error of the openings in voxels (the nearest rectangle with the same normal),
of the voxel fit and of the fit snapped to the triangles (``core.light_portals(..., mesh=)``),
and the seconds of each. Writes ``docs/light_portals_fit.csv``.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import core  # noqa: E402
from bench import light_portals_room as room  # noqa: E402
from core.scenes import daylit as sd  # noqa: E402

RESOLUTIONS = (64, 80, 96, 112, 128, 160, 192, 256)


def worst_error(rects, truth, vs):
    """Largest centre or edge error (voxels) of the best rectangle facing like ``truth``."""
    c, n, u, v = truth
    h = np.abs(u) + np.abs(v)

    def err(r):
        hr = np.abs(r.u) + np.abs(r.v)
        return max(np.abs(r.centre - c).max(), np.abs(r.centre - hr - (c - h)).max(),
                   np.abs(r.centre + hr - (c + h)).max()) / vs
    errs = [err(r) for r in rects if np.allclose(r.normal, n)]
    return min(errs) if errs else float("nan")


def scenes():
    """(sample, exterior names, interior names): the daylit samples and the issue's room."""
    out = [(sd.daylit_scene(n), sd.EXTERIOR[n], sd.INTERIOR[n]) for n in sd.DAYLIT_NAMES]
    return out + [(room.one_window_room(), room.EXTERIOR, ())]


def fit_row(sample, ext, inter, res, offset):
    """One CSV row: the grid ``offset`` voxels across the walls (0: fitted to the scene's bounds)."""
    lo, hi = sample.bounds
    vs = float((hi - lo).max()) / res
    grid = core.voxelize(sample.vertices, sample.triangles, voxel_size=vs,
                         bounds=(lo - (1 + np.asarray(offset)) * vs, hi + vs))
    result = core.analyze(grid, border="empty")
    t = time.perf_counter()
    lp = core.light_portals(result)
    t1 = time.perf_counter()
    snapped = core.light_portals(result, mesh=(sample.vertices, sample.triangles))
    t2 = time.perf_counter()
    worst = [max(worst_error(r.exterior, sd.passage_rectangle(sample, p), vs) for p in ext) for r in (lp, snapped)]
    return [sample.name, res, round(vs, 4), " ".join(f"{x:.2f}" for x in offset), len(lp.exterior), len(snapped.exterior),
            len(ext), len(lp.interior), len(inter), round(worst[0], 3), round(worst[1], 4),
            round(t1 - t, 3), round(t2 - t1, 3)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    ap.add_argument("--offsets", type=int, default=3, help="grid offsets per resolution (the first is 0)")
    args = ap.parse_args(argv)
    path = os.path.join(args.out, "light_portals_fit.csv")
    rng = np.random.default_rng(0)
    offsets = [np.zeros(3)] + [rng.uniform(0, 1, 3) for _ in range(args.offsets - 1)]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "resolution", "voxel_size", "grid_offset_voxels", "exterior_found",
                    "exterior_found_snapped", "exterior_expected", "interior_found", "interior_expected",
                    "worst_error_voxels", "worst_error_snapped_voxels", "seconds", "seconds_snapped"])
        for sample, ext, inter in scenes():
            for res in RESOLUTIONS:
                for offset in offsets:
                    row = fit_row(sample, ext, inter, res, offset)
                    w.writerow(row)
                    print(*row, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
