"""The section ratio against the ball ratio alone: named-space scores and the levels' histogram.

    python bench/constriction.py                       # real scenes 96-256 (two shifts), samples
    python bench/constriction.py --resolutions 128 --no-samples --histogram

Two labelings at the same ``merge``: ``ball``, the region hierarchy with the passage rule's
ball ratio alone (``core.region_hierarchy(..., section=False)``), and ``section``, the default
(the ball ratio, then the section ratio of :mod:`core.analysis.constriction`, then since
2026-12-22 the headroom and lintel cues of :mod:`core.analysis.headroom`). Rows as in
``bench/named_spaces.py``; ``--histogram`` prints the levels of the passage steps (level > 0)
of each real scene in bins of 0.05, to see whether the default cut sits in a gap.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import core  # noqa: E402
from bench import named_spaces, regions, spaces  # noqa: E402
from core.voxels.grid import border_values  # noqa: E402


def ball_tree(res):
    """``res``'s hierarchy rebuilt with the ball ratio alone."""
    return core.region_hierarchy(res.paper_labels, res.opening, res.leaf_roots, res.leaf_portals,
                                 res.leaf_regions, outside=border_values(res.paper_labels), section=False)


def ball_rule(res, merge):
    """``core.merge_regions`` of ``res`` with the ball-ratio hierarchy."""
    return core.merge_regions(replace(res, hierarchy=ball_tree(res)), merge)


def run_samples(res_list, merge):
    rows = []
    for name, scene in regions.scenes().items():
        for n in regions.resolutions(scene, res_list):
            grid, solid, back = regions.prepare(scene, n)
            space, names = regions.space_of(scene, grid, back)
            base = core.analyze(solid, merge=0)
            for lab, res in (("ball", ball_rule(base, merge)), ("section", core.merge_regions(base, merge))):
                rows.append(dict(scene=name, resolution=n, shift=0.0, turn=0.0, labeling=lab,
                                 **regions.score(res.labels, res.distance, space, len(names))))
    return rows


def histogram(res_list):
    """Passage-step levels of each real scene's two hierarchies, counted in bins of 0.05."""
    edges = np.linspace(0, 1, 21)
    print("bins: " + " ".join(f"{e:.2f}" for e in edges[:-1]))
    for name in spaces.annotated_scenes():
        mesh = regions.load_real(name)
        if mesh is None:
            continue
        scene = spaces.real_scene(name, mesh[0], mesh[1])
        for n in res_list:
            _, solid, _, _ = named_spaces.prepare(scene, n, (0, 0, 0))
            base = core.analyze(solid, merge=0)
            for lab, tree in (("ball", ball_tree(base)), ("section", base.hierarchy)):
                lev = tree.level[tree.level > 0]
                counts = np.histogram(lev, edges)[0]
                print(f"{name} {n} {lab}: " + " ".join(f"{c:4d}" for c in counts))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolutions", type=int, nargs="+", default=(96, 128, 160, 192, 256))
    ap.add_argument("--shifts", type=float, nargs="+", default=(0.0, 0.5))
    ap.add_argument("--merge", type=float, default=core.DEFAULT_MERGE)
    ap.add_argument("--no-samples", action="store_true")
    ap.add_argument("--histogram", action="store_true")
    args = ap.parse_args(argv)
    if args.histogram:
        histogram(args.resolutions)
        return
    rows = []
    for lab, rule in (("ball", ball_rule), ("section", None)):
        for row in named_spaces.run(spaces.annotated_scenes(), args.resolutions, args.shifts, args.merge,
                                    ("forest", "merged"), rule=rule, turns=(0.0,)):
            if row["labeling"] == "merged":
                rows.append(dict(row, labeling=lab))
    if not args.no_samples:
        rows += run_samples(args.resolutions, args.merge)
    print(regions.markdown(rows, named_spaces.COLUMNS))


if __name__ == "__main__":
    main()
