"""The camera's room only, and the world's sampling tuned, against the product's defaults.

    .venv/bin/python bench/light_portals_rooms.py [--samples 32] [--reference 256] [--seeds 3]

The daylit house with a window in its back room too (``daylit(east=...)``), the camera in the
main room, one render thread, 48 x 36 pixels: no portals, the product's portals over every
opening (5), those of the camera's room only (4, :func:`core.lights.rooms.openings_of_rooms`),
and no portals and every opening with Tune World Sampling (``openportals_addon.world_sampling``), against a long
reference with no portals and the default world (neither portals nor these settings change the
converged image). Prints the RMSE, the CPU seconds and the ratios against no portals at equal
samples and at equal time, sqrt(MSE_none * CPU_none / (MSE_x * CPU_x)).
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
from core.lights.rooms import openings_of_rooms  # noqa: E402
from core.scenes import daylit as sd  # noqa: E402

LP = importlib.import_module("openportals.openportals_addon.light_portals")  # the installed extension's
WS = importlib.import_module("openportals.openportals_addon.world_sampling")
SIZE = (48, 36)
EAST = (2.0, 3.4, 1.0, 2.2)


def _variants(scene):
    _, found = LP.make_light_portals(bpy.context, scene)
    LP.remove_light_portals()
    camera = openings_of_rooms(found, points=[tuple(scene.camera.matrix_world.translation)]).kept
    every = list(found.exterior)
    return {"none": ([], False), "every opening": (every, False), "camera's room": (list(camera.exterior), False),
            "none, world tuned": ([], True), "every opening, world tuned": (every, True)}


def _world(scene):
    w = scene.world.cycles
    return w.sampling_method, w.sample_map_resolution, scene.cycles.use_guiding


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
        scene = S.build(sd.daylit(east=EAST), world=world)
        bpy.context.view_layer.update()
        variants = _variants(scene)
        default = _world(scene)
        ref, *_ = S.render(scene, a.reference, seed=99, size=SIZE)
        rows = {}
        for name, (rects, tuned) in variants.items():
            LP.remove_light_portals()
            w = scene.world.cycles
            w.sampling_method, w.sample_map_resolution, scene.cycles.use_guiding = default
            if tuned:
                WS.tune_world_sampling(scene)
            if rects:
                LP.build_light_portals(scene, rects)
            rows[name] = (len(rects), *S.scored(scene, a.samples, a.seeds, ref, SIZE))
        S.print_ratios(world, rows)


if __name__ == "__main__":
    main()
