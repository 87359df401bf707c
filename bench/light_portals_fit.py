"""How well the light portals fit the generator's openings, over resolutions (core only, no Blender).

    .venv/bin/python bench/light_portals_fit.py [--out docs]

For each daylit sample and resolution: the number of openings to the world and between rooms
found against the generator's, the worst centre or edge error of each opening in voxels (the
nearest rectangle with the same normal), and the seconds of the measurement. Writes
``docs/light_portals_fit.csv``.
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
from core.scenes import daylit as sd  # noqa: E402

RESOLUTIONS = (64, 80, 96, 112, 128, 160, 192, 256)


def worst_error(rects, truth, vs):
    """Largest centre or half-extent error (voxels) of the best rectangle facing like ``truth``."""
    c, n, u, v = truth
    errs = [max(np.abs(r.centre - c).max(), np.abs(np.abs(r.u) + np.abs(r.v) - np.abs(u) - np.abs(v)).max()) / vs
            for r in rects if np.allclose(r.normal, n)]
    return min(errs) if errs else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    args = ap.parse_args(argv)
    path = os.path.join(args.out, "light_portals_fit.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "resolution", "voxel_size", "exterior_found", "exterior_expected",
                    "interior_found", "interior_expected", "worst_error_voxels", "seconds"])
        for name in sd.DAYLIT_NAMES:
            sample = sd.daylit_scene(name)
            for res in RESOLUTIONS:
                grid = core.voxelize(sample.vertices, sample.triangles, resolution=res)
                result = core.analyze(grid, border="empty")
                t = time.perf_counter()
                lp = core.light_portals(result)
                sec = time.perf_counter() - t
                errs = [worst_error(lp.exterior, sd.passage_rectangle(sample, p), grid.voxel_size)
                        for p in sd.EXTERIOR[name]]
                row = [name, res, round(grid.voxel_size, 4), len(lp.exterior), len(sd.EXTERIOR[name]),
                       len(lp.interior), len(sd.INTERIOR[name]), round(max(errs), 2), round(sec, 3)]
                w.writerow(row)
                print(*row, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
