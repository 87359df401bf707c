"""Does the fit of the issue's room's portal cost RMSE? Its rectangle against the window's, moved and resized.

    .venv/bin/python bench/light_portals_room_fit.py      # about a minute; not in make bench

The issue's room (``bench/light_portals_room.py``) under the uniform sky, 32 samples, seeds 0 and 1,
one thread, the benchmark's settings (``bench/light_portals_scene.py``); RMSE against a 256-sample
reference with the exact window portal (two halves), its own noise taken out. Variants: the
product's rectangle, the exact one, the exact one 5 % narrower, 5 % larger each way, and the
product's moved to the wall's inner plane. Prints one line per variant.
"""

from __future__ import annotations

import importlib
import os
import sys

import bpy  # noqa: F401  (before the add-on modules)
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from bench import light_portals_room as room  # noqa: E402
from bench import light_portals_scene as S  # noqa: E402  (loads the extension as the package openportals)
from core.scenes import daylit as sd  # noqa: E402

LP = importlib.import_module("openportals.openportals_addon.light_portals")


def main():
    sample = room.one_window_room()
    scene = S.build(sample, world="uniform")
    S.render(scene, 4)  # warm-up
    found, _ = LP.find_openings(bpy.context, scene)
    c, n, u, v = sd.passage_rectangle(sample, "window")
    LP.build_light_portals(scene, [(c, n, u, v)])
    a, b = (S.render(scene, 128, seed=s)[0] for s in (1000, 1001))
    ref, var = (a + b) / 2, float(np.mean((a - b) ** 2)) / 4
    r = found.exterior[0]
    variants = {"product": [r], "exact window": [(c, n, u, v)], "exact, 5 % narrower": [(c, n, 0.95 * u, v)],
                "exact, 5 % larger each way": [(c, n, 1.05 * u, 1.05 * v)],
                "product, moved to the wall's plane": [(np.array([r.centre[0], c[1], r.centre[2]]), r.normal, r.u, r.v)]}
    print(f"product rectangle: centre {r.centre.round(3)}, sides {np.round(2 * np.abs(r.u + r.v), 3)}")
    for name, rects in variants.items():
        LP.remove_light_portals()
        LP.build_light_portals(scene, rects)
        errs = [np.sqrt(max(S.rmse(S.render(scene, 32, seed=s)[0], ref) ** 2 - var, 0.0)) for s in (0, 1)]
        print(f"{name}: RMSE at 32 samples {errs[0]:.5f}, {errs[1]:.5f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
