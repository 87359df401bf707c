"""Named-space scores on the shared real scenes (OpenArena oa_rpg3dm2, Crytek Sponza).

    python bench/named_spaces.py                          # 96-256: unmoved, a shift, a 1 degree turn
    python bench/named_spaces.py --resolutions 96 128 --shifts 0 --turns 0

For each annotated scene (``tests/data/spaces``), resolution, sub-voxel shift and turn: voxelize,
keep the empty space the named spaces' centres reach (``core.keep_reachable``), and score
the paper's regions (``forest``, merge=0), the merged regions at ``--merge`` and the
watershed labeling with ``bench/regions.py``'s measures plus the paired score
(:func:`bench.spaces.paired_iou`). Prints one row per run and a markdown table.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import core  # noqa: E402
from bench import regions, spaces  # noqa: E402
from core.scenes.synthetic import moved_grid  # noqa: E402

COLUMNS = ("scene", "resolution", "shift", "turn", "labeling", "completeness", "purity", "separated",
           "paired", "regions")


def prepare(scene, n, shift, turn=0.0):
    """(grid, solid kept from the spaces' centres, space map, space names) of a real scene
    moved by ``shift`` voxels and turned ``turn`` degrees about z."""
    grid, fwd, back = moved_grid(scene, n, shift, turn, fill=False)
    seeds = np.array([grid.to_voxel(fwd(p)) for p in scene.points.values()], int)
    seeds = seeds[grid.contains(seeds)]
    seeds = seeds[~grid.solid[tuple(seeds.T)]]
    space, names = regions.space_of(scene, grid, back)
    return grid, core.keep_reachable(grid.solid, seeds), space, names


def run(names, res_list, shifts, merge, which=regions.LABELINGS, rule=None, turns=(0.0,)):
    """Score rows for every scene, resolution, shift and turn; ``rule(base, merge)`` makes the
    merged labeling (default :func:`core.merge_regions`)."""
    rows = []
    for name in names:
        mesh = regions.load_real(name)
        if mesh is None:
            print(f"{name}: not found beside the repository, skipped", flush=True)
            continue
        scene = spaces.real_scene(name, mesh[0], mesh[1])
        for n in res_list:
            for shift, turn in [(s, 0.0) for s in shifts] + [(0.0, a) for a in turns if a]:
                t = time.perf_counter()
                grid, solid, space, snames = prepare(scene, n, (shift,) * 3, turn)
                labs = regions.labelings(solid, merge, which)
                if rule is not None and "merged" in labs:
                    labs["merged"] = rule(labs["forest"], merge)
                for lab, res in labs.items():
                    rows.append(dict(scene=name, resolution=n, shift=shift, turn=turn, labeling=lab,
                                     **regions.score(res.labels, res.distance, space, len(snames))))
                print(f"{name} {n} shift {shift} turn {turn}: {time.perf_counter() - t:.1f} s", flush=True)
    return rows


#: Plan-view heights (share of the grid's z extent) that cut each scene's main floor.
PLAN_HEIGHT = {"oa_rpg3dm2": 0.5, "sponza_crytek_lowpoly": 0.2}
BEGIN, END = "<!-- named-spaces: begin -->", "<!-- named-spaces: end -->"


def worst_over_shifts(rows):
    """Per scene, resolution and labeling: the smallest score over the moves, the count range."""
    out = []
    for key in sorted({(r["scene"], r["resolution"], r["labeling"]) for r in rows},
                      key=lambda k: (k[0], k[1], regions.LABELINGS.index(k[2]) if k[2] in regions.LABELINGS else 9)):
        sel = [r for r in rows if (r["scene"], r["resolution"], r["labeling"]) == key]
        counts = [r["regions"] for r in sel]
        out.append(dict(scene=key[0], resolution=key[1], labeling=key[2],
                        **{k: min(r[k] for r in sel) for k in ("completeness", "purity", "separated", "paired")},
                        regions=f"{min(counts)}-{max(counts)}"))
    return out


def pictures(names, res_list, merge, out):
    """Plan views of the merged regions (``regions.plan``) at each resolution; their file names."""
    made = []
    for name in names:
        mesh = regions.load_real(name)
        if mesh is None:
            continue
        scene = spaces.real_scene(name, mesh[0], mesh[1])
        for n in res_list:
            _, solid, _, _ = prepare(scene, n, (0, 0, 0))
            path = os.path.join(out, f"named_{name}_{n}.png")
            regions.plan(core.merge_regions(core.analyze(solid, merge=0), merge), path, PLAN_HEIGHT.get(name, 0.3))
            made.append(os.path.basename(path))
    return made


def write_block(text, path=None):
    """Put ``text`` between the named-space markers of ``path`` (docs/regions.md; appended the
    first time)."""
    path = path or os.path.join(regions.DOCS, "regions.md")
    old = Path(path).read_text() if os.path.exists(path) else ""
    block = f"{BEGIN}\n{text.strip()}\n{END}\n"
    if BEGIN in old and END in old:
        new = old[: old.index(BEGIN)] + block + old[old.index(END) + len(END) + 1:]
    else:
        new = old.rstrip("\n") + "\n\n" + block
    with open(path, "w") as fh:
        fh.write(new)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", nargs="+", default=spaces.annotated_scenes())
    ap.add_argument("--resolutions", type=int, nargs="+", default=(96, 128, 160, 192, 256))
    ap.add_argument("--shifts", type=float, nargs="+", default=(0.0, 0.5))
    ap.add_argument("--turns", type=float, nargs="+", default=(1.0,), help="degrees about z (0: none)")
    ap.add_argument("--merge", type=float, default=core.DEFAULT_MERGE)
    ap.add_argument("--labelings", nargs="+", choices=regions.LABELINGS, default=regions.LABELINGS)
    ap.add_argument("--write", action="store_true",
                    help="put the table (worst over shifts) and plan views at 128 and 256 in docs/regions.md")
    args = ap.parse_args(argv)
    t = time.perf_counter()
    rows = run(args.scenes, args.resolutions, args.shifts, args.merge, tuple(args.labelings), turns=args.turns)
    print(regions.markdown(rows, COLUMNS))
    if args.write:
        table = regions.markdown(worst_over_shifts(rows), ("scene", "resolution", "labeling", "completeness",
                                                           "purity", "separated", "paired", "regions"))
        pics = pictures(args.scenes, (128, 256), args.merge, regions.DOCS)
        given = " ".join(argv if argv is not None else sys.argv[1:])
        write_block(f"## Named spaces on the real scenes\n\n`python bench/named_spaces.py {given}` "
                    f"({time.strftime('%Y-%m-%d')}, {time.perf_counter() - t:.0f} s, shifts "
                    f"{' '.join(map(str, args.shifts))} voxel, turns {' '.join(map(str, args.turns))} degree"
                    f" about z, merge {args.merge}); the smallest score over the moves, the range of region"
                    " counts. Spaces: tests/data/spaces.\n\n" + table +
                    "\nPlan views of the merged regions at 128 and 256:\n\n" +
                    " ".join(f"![{p}]({p})" for p in pics) + "\n")
    return rows


if __name__ == "__main__":
    main()
