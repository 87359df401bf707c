"""Headroom, lintels and a persistent cut against the default rule on the shared real scenes.

    python bench/headroom.py                          # 96-256, unmoved
    python bench/headroom.py --resolutions 128 --shifts 0 0.5
    python bench/headroom.py --samples                # the sample scenes: before and after

Labelings of one analysis (``core.analyze(solid, merge=0)``, the scenes scaled to metres),
all scored with ``bench/named_spaces.py``'s measures: ``section`` (the hierarchy's steps 0-5,
the rule before headroom and lintels, cut at ``--merge``), ``headroom`` (its passage steps
raised by :mod:`core.analysis.headroom`'s height ratio), ``lintel`` (headroom and the lintel
test, 0.2 m: step 6, the default), ``persist`` (the ``section`` tree cut in its widest gap of
levels in 0.25-0.75, :func:`core.analysis.constriction.widest_gap_cut`) and ``persist_lintel``
(the default tree cut so).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import replace

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import core  # noqa: E402
from bench import named_spaces, regions, spaces  # noqa: E402
from core.analysis.constriction import in_level_order, widest_gap_cut  # noqa: E402
from core.analysis.headroom import headroom_levels, lintel_voxels  # noqa: E402
from core.voxels.grid import border_values  # noqa: E402


def section_only(res):
    """``res`` with its hierarchy rebuilt without step 6 (headroom and lintels): the rule
    before it."""
    tree = core.region_hierarchy(res.paper_labels, res.opening, res.leaf_roots, res.leaf_portals,
                                 res.leaf_regions, outside=border_values(res.paper_labels))
    return replace(res, hierarchy=tree)


def relevel(res, lintel=None):
    """``res`` with its hierarchy's levels raised by the headroom (and lintel) cues."""
    t = res.hierarchy
    lev = headroom_levels(t.left, t.right, t.level, t.voxel_count, res.paper_labels, res.leaf_portals, lintel)
    left, right, lev, r, vol = in_level_order(t.leaves, t.left, t.right, lev, t.root_opening, t.voxel_count)
    tree = core.RegionHierarchy(leaves=t.leaves, left=left, right=right, level=lev, root_opening=r,
                                voxel_count=vol)
    return replace(res, hierarchy=tree)


def variants(base, merge, lintel_vox):
    """{name: (result, merge used)}; ``base`` is ``core.analyze``'s (the default rule)."""
    old = section_only(base)
    lin = base if lintel_vox == lintel_voxels(base.voxel_size) else relevel(old, lintel=lintel_vox)
    return {"section": (old, merge), "headroom": (relevel(old), merge), "lintel": (lin, merge),
            "persist": (old, widest_gap_cut(old.hierarchy.level)),
            "persist_lintel": (lin, widest_gap_cut(lin.hierarchy.level))}


def run_samples(res_list, merge):
    """The sample scenes, unmoved: ``section`` (steps 0-5) against the default (step 6 too)."""
    rows = []
    for name, scene in regions.scenes().items():
        for n in regions.resolutions(scene, res_list):
            grid, solid, back = regions.prepare(scene, n)
            space, names = regions.space_of(scene, grid, back)
            base = core.analyze(solid, merge=0)
            for lab, res in (("section", section_only(base)), ("lintel", base)):
                cut = core.merge_regions(res, merge)
                rows.append(dict(scene=name, resolution=n, shift=0.0, labeling=lab, merge=merge,
                                 **regions.score(cut.labels, cut.distance, space, len(names))))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolutions", type=int, nargs="+", default=(96, 128, 160, 192, 256))
    ap.add_argument("--shifts", type=float, nargs="+", default=(0.0,))
    ap.add_argument("--merge", type=float, default=core.DEFAULT_MERGE)
    ap.add_argument("--lintel-voxels", type=int, default=None, help="the lintel depth in voxels (default: 0.2 m)")
    ap.add_argument("--samples", action="store_true", help="the sample scenes instead of the real ones")
    args = ap.parse_args(argv)
    rows = run_samples(args.resolutions, args.merge) if args.samples else []
    for name in [] if args.samples else spaces.annotated_scenes():
        mesh = regions.load_real(name)
        if mesh is None:
            print(f"{name}: not found beside the repository, skipped", flush=True)
            continue
        scene = spaces.real_scene(name, mesh[0], mesh[1])
        for n in args.resolutions:
            for shift in args.shifts:
                t0 = time.perf_counter()
                grid, solid, space, snames = named_spaces.prepare(scene, n, (shift,) * 3)
                base = core.analyze(solid, merge=0)
                lintel = args.lintel_voxels or lintel_voxels(grid.voxel_size)
                for lab, (res, t) in variants(base, args.merge, lintel).items():
                    cut = core.merge_regions(res, t)
                    rows.append(dict(scene=name, resolution=n, shift=shift, labeling=lab, merge=round(t, 3),
                                     **regions.score(cut.labels, cut.distance, space, len(snames))))
                print(f"{name} {n} shift {shift}: {time.perf_counter() - t0:.1f} s", flush=True)
    print(regions.markdown(rows, ("scene", "resolution", "shift", "labeling", "merge", "completeness",
                                  "purity", "separated", "paired", "regions")))
    return rows


if __name__ == "__main__":
    main()
