"""Light portals behind glass: the benchmark's room with a Glass pane in its window, uniform sky.

    .venv/bin/python bench/light_portals_glass.py [--samples 32] [--reference 256] [--seeds 2] [--size 48 36]

Cycles' shadow rays stop at the pane, so a portal over the window guides no light through it.
Variants, one render thread, 48 x 36 pixels (``--size``): no portals; the product's portal; the portal with
Let Light Portals Through Glass (the pane's Shadow ray visibility off). Each is scored against a
long reference of the same scene: the option changes the converged image (with the pane in the
shadow rays' way the room gets about half the light), so the error is also given relative to the
reference's mean. Prints the RMSE, the CPU seconds and the ratios against no portals, at equal
samples and at equal time, sqrt(MSE_none * CPU_none / (MSE_x * CPU_x)), on the relative errors.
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

from bench import light_portals_room as room  # noqa: E402
from bench import light_portals_scene as S  # noqa: E402  (loads the extension as the package openportals)
from core.scenes import daylit as sd  # noqa: E402
from core.scenes import samples  # noqa: E402

LP = importlib.import_module("openportals.openportals_addon.light_portals")  # the installed extension's
SIZE = (48, 36)


def glazed_room():
    """The room under a uniform sky, a 2 cm Glass pane in the middle of its window's wall."""
    sample = room.one_window_room()
    scene = S.build(sample, world="uniform")
    c, _, u, v = sd.passage_rectangle(sample, "window")
    half = np.abs(u) + np.abs(v)
    verts, tris = samples.box(c - half - [0, 0.11, 0], c + half - [0, 0.09, 0])
    me = bpy.data.meshes.new("Pane")
    me.from_pydata(verts.tolist(), [], tris.tolist())
    ob = bpy.data.objects.new("Pane", me)
    scene.collection.objects.link(ob)
    mat = bpy.data.materials.new("Glass")
    if mat.node_tree is None:
        mat.use_nodes = True
    nt = mat.node_tree
    out = next(n for n in nt.nodes if n.type == "OUTPUT_MATERIAL")
    nt.links.new(nt.nodes.new("ShaderNodeBsdfGlass").outputs[0], out.inputs["Surface"])
    me.materials.append(mat)
    return scene, ob


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    S.render_arguments(ap, size=SIZE)
    a = ap.parse_args(argv)
    size = tuple(a.size)
    scene, pane = glazed_room()
    LP.make_light_portals(bpy.context, scene)
    refs = {}
    for through in (False, True):
        pane.visible_shadow = not through
        refs[through], *_ = S.render(scene, a.reference, seed=99, size=size)
    rows = {}
    variants = (("none", False, False), ("portal", True, False), ("none + through glass", False, True),
                ("portal + through glass", True, True))
    for name, portals, through in variants:
        pane.visible_shadow = not through
        coll = bpy.data.collections.get(LP.COLLECTION)
        coll.hide_render = not portals
        rows[name] = (*S.scored(scene, a.samples, a.seeds, refs[through], size), float(refs[through].mean()))
    S.print_relative(a.samples, a.seeds, rows)


if __name__ == "__main__":
    main()
