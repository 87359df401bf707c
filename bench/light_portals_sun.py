"""Light portals under an HDRI with a sun: none, the product's portals, and the portals with Sun as a Lamp.

    .venv/bin/python bench/light_portals_sun.py [--samples 32] [--reference 256] [--seeds 2] [--size 48 36]
                                                [--hdri sunrise | FILE] [--turn 180]

The daylit room under the benchmark's HDRI (a 2-degree sun of irradiance 10 over a sky of 2.5), or
under a photographed one (``--hdri``: an image file, or one of the CC0 maps Blender ships as world
studio lights, by name: ``sunrise`` has a sun the product finds), one render thread, 48 x 36
pixels (``--size``). Sun as a Lamp replaces the image's sun by a Sun lamp of the same
irradiance and width, so its converged image is not quite the HDRI's (a lamp and a disc of pixels
differ a little): each variant is scored against a long reference of its own scene (no portals),
and the error also relative to that reference's mean. Prints the RMSE, the CPU seconds and the
ratios against no portals at equal samples and at equal time, sqrt(MSE_none * CPU_none / (MSE_x * CPU_x)).
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from bench import light_portals_scene as S  # noqa: E402  (loads the extension as the package openportals)
from core.scenes import daylit as sd  # noqa: E402

LP = importlib.import_module("openportals.openportals_addon.light_portals")  # the installed extension's
SUN = importlib.import_module("openportals.openportals_addon.sun")
SIZE = (48, 36)


def score(scene, a, variants, size=SIZE):
    """{name: (RMSE, spread, CPU s, reference mean)} of ``variants`` (name, portals on) against one reference."""
    coll = bpy.data.collections.get(LP.COLLECTION)
    coll.hide_render = True
    ref, *_ = S.render(scene, a.reference, seed=99, size=size)
    rows = {}
    for name, portals in variants:
        coll.hide_render = not portals
        rows[name] = (*S.scored(scene, a.samples, a.seeds, ref, size), float(ref.mean()))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    S.render_arguments(ap, size=SIZE)
    ap.add_argument("--hdri", help="an image file, or the name of one of Blender's photographed studio lights "
                    "(sunrise, sunset, city, ...); default: the generated map")
    ap.add_argument("--turn", type=float, default=0.0,
                    help="turn the house and its camera this many degrees about z (180: its windows face away from "
                         "the sun of both maps)")
    a = ap.parse_args(argv)
    size = tuple(a.size)
    path = a.hdri if a.hdri is None or os.path.isfile(a.hdri) else S.studio_light(a.hdri)
    scene = S.build(sd.daylit(), world="hdri", hdri=path)
    if a.turn:
        from mathutils import Matrix
        turn = Matrix.Rotation(math.radians(a.turn), 4, "Z")
        bpy.context.view_layer.update()  # the objects' world matrices as their locations say
        for ob in scene.objects:
            if ob.parent is None:
                ob.matrix_world = turn @ ob.matrix_world
        bpy.context.view_layer.update()
    found = SUN.world_sun(scene)
    print(f"world: {path or 'generated map'}; its sun: {SUN.describe(found) if found else 'none found'}", flush=True)
    if found is None:
        raise SystemExit("no sun found in this world: the benchmark compares portals with and without Sun as a Lamp")
    LP.make_light_portals(bpy.context, scene, allow_sun=True)  # the portals under the sun are measured
    rows = score(scene, a, (("none", False), ("portals", True)), size)
    SUN.sun_as_lamp(scene, found)
    rows.update(score(scene, a, (("none, Sun as a Lamp", False), ("portals, Sun as a Lamp", True)), size))
    S.print_relative(a.samples, a.seeds, rows)


if __name__ == "__main__":
    main()
