"""Cycles' light portals against its path guiding, at equal time, in one table.

    .venv/bin/python bench/light_portals_guiding.py [--samples 32] [--reference 512] [--seeds 3]
                                                    [--size 96 72] [--cases daylit/uniform bay_20/uniform ...]

Cases: the sample interiors lit only by the sky (the daylit house and the benchmark's one-window
room, each under a uniform sky and the Sky Texture) and the generated family of
``core/scenes/interiors.py`` under a uniform sky (a bay wall turned 20 degrees, the polygonal
apse, two storeys joined by a stairwell; the camera on the ground floor). Variants: no portals,
the product's portals (``make_light_portals``, as the operator makes them), Cycles' path guiding
(its defaults, CPU only) and the product's portals with guiding. Cycles CPU, one thread pinned to
one core, fixed seeds, denoising and adaptive sampling off. RMSE against a long reference without
portals or guiding (neither changes the converged image); its own noise is left in, so the
ratios lean towards 1. Prints the table: RMSE (spread over the seeds), CPU s, and the ratios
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

from bench import light_portals_room as room  # noqa: E402
from bench import light_portals_scene as S  # noqa: E402  (loads the extension as the package openportals)
from core.scenes import daylit as sd  # noqa: E402
from core.scenes import interiors as si  # noqa: E402

LP = importlib.import_module("openportals.openportals_addon.light_portals")  # the installed extension's

# the family's rooms, each with a camera in it looking at its windows: (builder, camera, target)
FAMILY = {"bay_20": (lambda: si.bay_room(20.0), (0.5, 3.5, 1.5), (3.5, 0.5, 1.3)),
          "apse": (si.apse_room, (0.5, 2.0, 1.5), (5.5, 2.0, 1.4)),
          "storeys_2": (si.storeys_room, (0.5, 3.5, 1.3), (3.5, 0.5, 1.3))}
CASES = ("daylit/uniform", "daylit/sky", f"{room.NAME}/uniform", f"{room.NAME}/sky",
         "bay_20/uniform", "apse/uniform", "storeys_2/uniform")
VARIANTS = ("none", "product", "guiding", "product + guiding")


def sample_of(name):
    if name == "daylit":
        return sd.daylit_scene(name)
    if name == room.NAME:
        return room.one_window_room()
    build, camera, target = FAMILY[name]
    return S.interior_sample(build(), camera, target)


def case_rows(case, a):
    """{variant: (portals, RMSE, spread, CPU s)} of one case."""
    name, world = case.split("/")
    scene = S.build(sample_of(name), world=world)
    bpy.context.view_layer.update()
    _, found = LP.make_light_portals(bpy.context, scene)
    rects = list(found.exterior)
    LP.remove_light_portals()
    scene.cycles.use_guiding = False
    ref, *_ = S.render(scene, a.reference, seed=99, size=a.size)
    rows = {}
    for variant in VARIANTS:
        LP.remove_light_portals()
        portals = "product" in variant
        if portals:
            LP.build_light_portals(scene, rects)
        scene.cycles.use_guiding = "guiding" in variant
        rows[variant] = (len(rects) if portals else 0, *S.scored(scene, a.samples, a.seeds, ref, a.size))
    scene.cycles.use_guiding = False
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    S.render_arguments(ap, reference=512, seeds=3, size=(96, 72))
    ap.add_argument("--cases", nargs="+", default=CASES)
    a = ap.parse_args(argv)
    a.size = tuple(a.size)
    print(f"| case | variant ({a.samples} samples, {a.seeds} seeds, {a.size[0]} x {a.size[1]}) | portals | "
          "RMSE (spread) | CPU s | equal samples vs none | equal time vs none |")
    print("|---|---|---|---|---|---|---|")
    for case in a.cases:
        S.print_ratios(case, case_rows(case, a))
    print(f"load average after: {os.getloadavg()[0]:.1f} over {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
