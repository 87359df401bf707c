"""One portal per wall against one per opening, and small openings left out beside a large one.

    .venv/bin/python bench/light_portals_merge.py [--samples 32] [--reference 256] [--seeds 3]
                                                  [--size 48 36] [--scenes daylit row_6 row_6_large]
                                                  [--worlds uniform sky]

Scenes: the daylit room, whose south wall has two windows; a long room with a row of six small
windows (0.6 x 0.9 m) in its south wall (``core.scenes.interiors.row_room``); the same with a
large window (2.4 x 1.6 m) in the north wall. Variants: no portals, the product's portals (one
per opening), the openings of each wall under one rectangle
(:func:`core.lights.merge.merged_by_wall`) and, with a large window, the large one alone (the
small ones skipped). Cycles CPU, one render thread, against a long reference with no portals
(portals do not change the converged image). Prints the RMSE, the CPU seconds and the ratios
against no portals at equal samples and at equal time, sqrt(MSE_none * CPU_none / (MSE_x * CPU_x)).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

import bpy
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from bench import light_portals_scene as S  # noqa: E402  (loads the extension as the package openportals)
from core.lights.merge import merged_by_wall  # noqa: E402
from core.scenes import daylit as sd  # noqa: E402
from core.scenes import interiors as si  # noqa: E402

LP = importlib.import_module("openportals.openportals_addon.light_portals")  # the installed extension's
ROW_CAMERA = ((4.0, 3.4, 1.6), (4.0, 0.0, 1.2))  # in the row room, looking at the row of windows
SCENES = {"daylit": sd.daylit,
          "row_6": lambda: S.interior_sample(si.row_room(6), *ROW_CAMERA),
          "row_6_large": lambda: S.interior_sample(si.row_room(6, large=(2.4, 1.6)), *ROW_CAMERA)}


def variants(found):
    """{name: rectangles} of one scene's openings."""
    rects = list(found.exterior)
    out = {"none": [], "one per opening": rects, "one per wall": list(merged_by_wall(found).exterior)}
    areas = np.array([r.area for r in rects])
    if len(rects) > 1 and areas.max() > 3 * np.sort(areas)[-2]:
        out["the largest alone"] = [rects[int(np.argmax(areas))]]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    S.render_arguments(ap, seeds=3)
    ap.add_argument("--scenes", nargs="+", default=list(SCENES), choices=list(SCENES))
    ap.add_argument("--worlds", nargs="+", default=["uniform", "sky"])
    a = ap.parse_args(argv)
    size = tuple(a.size)
    print(f"| scene / world | variant ({a.samples} samples, {a.seeds} seeds, {size[0]} x {size[1]}) | portals | "
          "RMSE (spread) | CPU s | equal samples vs none | equal time vs none |")
    print("|---|---|---|---|---|---|---|")
    for name in a.scenes:
        for world in a.worlds:
            scene = S.build(SCENES[name](), world=world)
            bpy.context.view_layer.update()
            _, found = LP.make_light_portals(bpy.context, scene)
            LP.remove_light_portals()
            ref, *_ = S.render(scene, a.reference, seed=99, size=size)
            rows = {}
            for variant, rects in variants(found).items():
                LP.remove_light_portals()
                if rects:
                    LP.build_light_portals(scene, rects)
                rows[variant] = (len(rects), *S.scored(scene, a.samples, a.seeds, ref, size))
            S.print_ratios(f"{name} / {world}", rows)
    print(f"load average after: {os.getloadavg()[0]:.1f} over {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
