"""One portal per wall against one per opening: the daylit room, whose south wall has two windows.

    .venv/bin/python bench/light_portals_merge.py [--samples 32] [--reference 256] [--seeds 3]

Under a uniform sky and the Sky Texture, one render thread, 48 x 36 pixels: no portals, the
product's four portals (one per opening) and three (the south wall's two windows under one
rectangle, :func:`core.lights.merge.merged_by_wall`), against a long reference with no portals
(portals do not change the converged image). Prints the RMSE, the CPU seconds and the ratios
against no portals at equal samples and at equal time, sqrt(MSE_none * CPU_none / (MSE_x * CPU_x)).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from bench import light_portals_scene as S  # noqa: E402  (loads the extension as the package openportals)
from core.lights.merge import merged_by_wall  # noqa: E402
from core.scenes import daylit as sd  # noqa: E402

LP = importlib.import_module("openportals.openportals_addon.light_portals")  # the installed extension's
SIZE = (48, 36)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=32)
    ap.add_argument("--reference", type=int, default=256)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--worlds", default="uniform,sky")
    a = ap.parse_args(argv)
    print(f"| world | variant ({a.samples} samples, {a.seeds} seeds) | portals | RMSE (spread) | CPU s | "
          "equal samples vs none | equal time vs none |")
    print("|---|---|---|---|---|---|---|")
    for world in a.worlds.split(","):
        scene = S.build(sd.daylit(), world=world)
        _, found = LP.make_light_portals(bpy.context, scene)
        variants = {"none": [], "one per opening": list(found.exterior), "one per wall": list(merged_by_wall(found).exterior)}
        LP.remove_light_portals()
        ref, *_ = S.render(scene, a.reference, seed=99, size=SIZE)
        rows = {}
        for name, rects in variants.items():
            LP.remove_light_portals()
            if rects:
                LP.build_light_portals(scene, rects)
            rows[name] = (len(rects), *S.scored(scene, a.samples, a.seeds, ref, SIZE))
        S.print_ratios(world, rows)


if __name__ == "__main__":
    main()
