"""Are the regions the spaces a person would name? Four measures and a paired score, per labeling.

    python bench/regions.py                 # default run (about 3 minutes): resolutions 64-192
    python bench/regions.py --full          # 64-512; long (an hour on a shared 2-core machine)
    python bench/regions.py --scenes ajar_door --resolutions 128 256 --no-real

For every sample scene (``core.scenes.SAMPLE_NAMES``: the ajar door, the corridor, the church,
the house, the daylit rooms and the ajar door open to the sky), every resolution that keeps
the scene's narrowest named passage at least 2 voxels wide, the unmoved scene, sub-voxel shifts
and a 1 degree turn about z, and three labelings (``forest`` at merge=0: the paper's regions;
``merged``: the same at the default merge; ``watershed``: the paper's future-work labeling):

- *completeness*: per named space (``scene.areas``; a voxel in nested boxes belongs to the
  smallest), the share of its empty voxels at least 2 voxels from the scene (D >= 2) that lie
  in its dominant region; the table gives the smallest over the spaces;
- *purity*: per region holding at least 1 % of the empty volume, the share of its voxels in
  named spaces that lie in its dominant space; the smallest;
- *separated*: the share of named spaces whose dominant region is no other space's;
- *paired*: the mean IoU of each named space with its region, paired one to one
  (:func:`bench.spaces.paired_iou`);
- *dust*: the share of the empty volume in regions holding under 0.1 % each;
- *regions*: the region count.

The empty space is what the scene's named points reach (``core.keep_reachable``), as a user
analysing a building from inside would set it up. Writes docs/regions.csv, docs/regions.md and,
with the real scenes (../shared/scenes), region counts against resolution on Sponza and
OpenArena and plan-view pictures docs/regions_<scene>_<labeling>.png.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import core  # noqa: E402
from bench.spaces import paired_iou  # noqa: E402
from core.io import picture  # noqa: E402
from core.scenes import SAMPLE_NAMES, sample_scene  # noqa: E402
from core.scenes.synthetic import moved_grid  # noqa: E402

DOCS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs")
LABELINGS = ("forest", "merged", "watershed")
SHIFTS = ((0, 0, 0), (0.5, 0.5, 0.5), (0.25, 0.75, 0.4))


def scenes():
    """{name: SampleScene} of every sample scene in the registry (``core.scenes.SAMPLE_NAMES``:
    the lamp-lit samples, the house and the daylit ones)."""
    return {n: sample_scene(n) for n in SAMPLE_NAMES}


def narrowest(scene) -> float:
    """The narrowest named passage of a scene, metres (its generator's ``narrowest_passage``)."""
    if not scene.narrowest_passage > 0:
        raise ValueError(f"sample scene {scene.name!r} declares no narrowest passage")
    return float(scene.narrowest_passage)


def resolutions(scene, candidates):
    """The candidates (voxels along the longest side) that keep the narrowest passage >= 2 voxels."""
    lo, hi = scene.bounds
    side = float((hi - lo).max())
    return [n for n in candidates if narrowest(scene) / (side / n) >= 2.0]


def prepare(scene, n, shift=(0, 0, 0), angle=0.0):
    """Voxelize the scene moved by ``shift`` voxels and turned ``angle`` degrees about z on a
    grid fixed to the unmoved bounds; keep what the named points reach. Returns
    (grid, solid, back) where ``back`` maps world points of the moved scene to the unmoved one."""
    grid, fwd, back = moved_grid(scene, n, shift, angle)
    seeds = np.array([grid.to_voxel(fwd(p)) for p in scene.points.values()], int)
    seeds = seeds[grid.contains(seeds)]  # a point outside the grid (the daylit "outside"): skipped
    seeds = seeds[~grid.solid[tuple(seeds.T)]]
    return grid, core.keep_reachable(grid.solid, seeds), back


def space_of(scene, grid, back) -> np.ndarray:
    """int8 array: index+1 of the named space of each voxel centre (a voxel in two boxes goes to
    the smaller box), 0 if none; and the spaces' names. A space is one box (``scene.areas``) or,
    where the scene has ``boxes``, several."""
    boxes = getattr(scene, "boxes", None) or {k: [b] for k, b in scene.areas.items()}
    names = sorted(boxes, key=lambda k: min(np.prod(hi - lo) for lo, hi in boxes[k]))
    idx = np.indices(grid.shape).reshape(3, -1).T
    pts = back(grid.to_world(idx))
    out = np.zeros(len(pts), np.int8)
    every = [(np.prod(hi - lo), i, lo, hi) for i, k in enumerate(names) for lo, hi in boxes[k]]
    for _, i, lo, hi in sorted(every, key=lambda e: -e[0]):  # smallest last: it wins
        out[np.all((pts > lo) & (pts < hi), axis=1)] = i + 1
    return out.reshape(grid.shape), names


def score(labels, distance, space, nspaces) -> dict:
    """The four measures (and ``separated``) of one labeling; see the module notes."""
    lab = labels.reshape(-1).astype(np.int64)
    sp = space.reshape(-1).astype(np.int64)
    empty = lab > 0
    nreg = int(lab.max())
    vol = np.bincount(lab[empty], minlength=nreg + 1)
    total = vol.sum()
    joint = np.zeros((nspaces + 1, nreg + 1), np.int64)
    core_vox = empty & (distance.reshape(-1) >= 2)
    np.add.at(joint, (sp[core_vox], lab[core_vox]), 1)
    comp, dominant = [], []
    for s in range(1, nspaces + 1):
        row = joint[s]
        if row.sum() == 0:
            continue
        dominant.append(int(row.argmax()))
        comp.append(row.max() / row.sum())
    both = np.zeros((nspaces + 1, nreg + 1), np.int64)
    np.add.at(both, (sp[empty], lab[empty]), 1)
    pur = []
    for r in np.flatnonzero(vol >= 0.01 * total):
        col = both[1:, r]
        if r and col.sum():
            pur.append(col.max() / col.sum())
    sep = np.mean([dominant.count(d) == 1 for d in dominant]) if dominant else float("nan")
    dust = vol[1:][vol[1:] < 0.001 * total].sum() / total
    return dict(completeness=float(min(comp)), purity=float(min(pur)) if pur else float("nan"),
                separated=float(sep), paired=paired_iou(lab, sp, nspaces), dust=float(dust), regions=nreg)


def labelings(solid, merge, which=LABELINGS):
    """{labeling name: analysis result} for the labelings ``which``, sharing one analysis."""
    base = core.analyze(solid, merge=0)
    out = {"forest": base, "merged": core.merge_regions(base, merge)}
    if "watershed" in which:
        out["watershed"] = core.analyze(solid, merge=0, labeling="watershed")
    return {k: out[k] for k in which}


def run_samples(res_list, shifts, angles, merge, only=None, done=None, which=LABELINGS):
    """Score the labelings ``which`` of every scene, resolution and move; ``done(rows)`` after
    each scene."""
    rows = []
    for name, scene in scenes().items():
        if only and name not in only:
            continue
        for n in resolutions(scene, res_list):
            for move in [("shift", s, 0.0) for s in shifts] + [("turn", (0, 0, 0), a) for a in angles]:
                t = time.perf_counter()
                grid, solid, back = prepare(scene, n, move[1], move[2])
                space, names = space_of(scene, grid, back)
                counts = {}
                for lab, res in labelings(solid, merge, which).items():
                    row = dict(scene=name, resolution=n, shape="x".join(map(str, grid.shape)),
                               move=f"{move[0]} {move[1]}" if move[0] == "shift" else f"turn {move[2]}",
                               labeling=lab, **score(res.labels, res.distance, space, len(names)))
                    rows.append(row)
                    counts[lab] = row["regions"]
                print(f"{name} {n} {rows[-1]['move']}: {time.perf_counter() - t:.1f} s, regions {counts}",
                      flush=True)
        if done:
            done(rows)
    return rows


def run_merges(merges, res_list, only=None):
    """Score the merged labeling at several ``merge`` values (unmoved scenes): to choose the default."""
    rows = []
    for name, scene in scenes().items():
        if only and name not in only:
            continue
        for n in resolutions(scene, res_list):
            grid, solid, back = prepare(scene, n)
            space, names = space_of(scene, grid, back)
            base = core.analyze(solid, merge=0)
            for m in merges:
                res = core.merge_regions(base, m)
                rows.append(dict(scene=name, resolution=n, merge=m,
                                 **score(res.labels, res.distance, space, len(names))))
    return rows


def load_real(name):
    """Vertices and triangles of a shared scene (../shared/scenes), or None."""
    sys.path.insert(0, os.path.join(os.path.dirname(DOCS), "tests", "core"))
    from scenes import read_obj, scene_path  # the tests' finder: ../shared/scenes beside the repo
    path = scene_path(name)
    return None if path is None else read_obj(path)


def run_real(res_list, merge, pictures=True, out=DOCS):
    """Region counts against resolution on Sponza and OpenArena, and plan views at the finest.

    Sealed cavities (6-connected empty spaces under 1 % of the empty volume) are made scene:
    the meshes are not closed, and each cavity inside them would count as a region."""
    rows = []
    for name in ("sponza_crytek_lowpoly", "oa_rpg3dm2"):
        mesh = load_real(name)
        if mesh is None:
            print(f"{name}: not found beside the repository, skipped", flush=True)
            continue
        v, t = mesh[0], mesh[1]
        for n in res_list:
            grid = core.voxelize(v, t, resolution=n)
            labs = labelings(without_cavities(grid.solid), merge)
            for lab, res in labs.items():
                rows.append(dict(scene=name, resolution=n, labeling=lab, regions=len(res.regions),
                                 portals=len(res.portals)))
            print(f"{name} {n}: " + ", ".join(f"{k} {len(r.regions)}" for k, r in labs.items()), flush=True)
        if pictures:
            for lab, res in labs.items():
                plan(res, os.path.join(out, f"regions_{name}_{lab}.png"))
    return rows


def without_cavities(solid, share=0.01):
    """``solid`` with every 6-connected empty space under ``share`` of the empty volume filled."""
    from core.analysis.labeling import components6
    comp = components6(~solid)
    size = np.bincount(comp.reshape(-1))
    small = size < share * size[1:].sum()
    small[0] = False
    return solid | small[comp]


def plan(res, path, height=0.3):
    """A plan view: the labels of the horizontal slice at ``height`` of the grid's z extent."""
    k = int(res.labels.shape[2] * height)
    img = picture.label_slice(res.labels, 2, k, res.portals, scale=3)
    picture.write_png(path, img[::-1].transpose(1, 0, 2)[::-1])


def summary(rows):
    """Per scene and labeling: the worst measure over resolutions and moves, and the count range."""
    out = []
    keys = sorted({(r["scene"], r["labeling"]) for r in rows}, key=lambda k: (k[0], LABELINGS.index(k[1])))
    for scene, lab in keys:
        sel = [r for r in rows if r["scene"] == scene and r["labeling"] == lab]
        counts = [r["regions"] for r in sel]
        out.append(dict(scene=scene, labeling=lab,
                        resolutions=" ".join(str(n) for n in sorted({r["resolution"] for r in sel})),
                        completeness=min(r["completeness"] for r in sel),
                        purity=min(r["purity"] for r in sel),
                        separated=min(r["separated"] for r in sel),
                        paired=min(r["paired"] for r in sel),
                        dust=max(r["dust"] for r in sel),
                        regions=f"{min(counts)}-{max(counts)}"))
    return out


def merge_summary(rows):
    """Per merge value and scene: the worst measures over the resolutions and the count range."""
    out = []
    for m in sorted({r["merge"] for r in rows}):
        for scene in sorted({r["scene"] for r in rows}):
            sel = [r for r in rows if r["merge"] == m and r["scene"] == scene]
            counts = [r["regions"] for r in sel]
            out.append(dict(merge=m, scene=scene, completeness=min(r["completeness"] for r in sel),
                            purity=min(r["purity"] for r in sel),
                            separated=min(r["separated"] for r in sel),
                            dust=max(r["dust"] for r in sel), regions=f"{min(counts)}-{max(counts)}"))
    return out


def markdown(rows, cols):
    def fmt(v):
        return f"{v:.3f}" if isinstance(v, float) else str(v)
    head = "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n"
    return head + "".join("| " + " | ".join(fmt(r[c]) for c in cols) + " |\n" for r in rows)


RULE = """
## The rule (core/analysis/hierarchy.py)

The leaves are the paper's regions (Definition 9 with the connectivity rule). Steps, each a
merge of two nodes of the tree at a level in [0, 1): (0) with `border="empty"`, the regions on
the grid's border join the largest of them: beyond the grid nothing narrows the way between
them (pockets of padding air, the slabs of air the border cuts off around a building seen
through its windows, a roofless room); (1) slivers, regions under 0.2 % of the empty volume of
their connected space, join the neighbour they share the most faces with; (2) shallow regions,
whose volume over portal area is under their own root opening (a doorway inside a wall, the
gap between two columns, a window recess, the air over a table), join the neighbour they open
onto most widely (most shared faces; where two tie, the larger root opening: the gap between
two columns joins the nave, not the aisle); steps 0-2 at level 0; (3) then neighbours merge in
order of ``1 - p / max(rA, rB)``, p the portal's passage radius (the largest opening found on
both sides of one of its faces), rA and rB the root openings; (4) each such step is raised to
``1 - f / min(sA, sB)`` where that is higher, f the portal's faces along their main axis and
sA, sB the two nodes' mean sections across it (volume over extent), the open share of the
wall between them. ``merge=t`` applies the steps of level below t: two regions merge when the
biggest ball passing between them is more than (1 - t) times as wide as the biggest ball of
the larger one and the opening covers more than (1 - t) of the smaller one's section.
``merge=0`` is the paper's labeling exactly.

Rays through the portals of these merged regions toward a target room (`python bench/claims.py
--reach`, `visibility="through"`): docs/sampling.md.
"""


def write(rows, merges, real, args, seconds, out=DOCS):
    rows = sorted(rows, key=lambda r: (r["scene"], r["resolution"], r["move"], LABELINGS.index(r["labeling"])))
    with open(os.path.join(out, "regions.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    parts = [f"# Regions a person would name: the benchmark\n\n`python bench/regions.py {' '.join(args)}`"
             f" ({seconds:.0f} s{'; the sample rows read back from docs/regions.csv' if '--reuse' in args else ''};"
             " machine shared with other jobs). Measures as in the module"
             " docstring of `bench/regions.py`; every row of `docs/regions.csv` is one scene,"
             " resolution, move (sub-voxel shift or 1 degree turn) and labeling.\n",
             f"Goals: completeness and purity >= 0.95, dust <= 0.01, region count"
             f" varying by at most one. Default merge = {core.DEFAULT_MERGE}.\n",
             "## Worst case over resolutions and moves\n",
             markdown(summary(rows), ("scene", "labeling", "resolutions", "completeness", "purity",
                                      "separated", "paired", "dust", "regions"))]
    if merges:
        parts += ["\n## Choosing `merge` (merged labeling, unmoved scenes; worst over resolutions)\n",
                  markdown(merge_summary(merges), ("merge", "scene", "completeness", "purity",
                                                   "separated", "dust", "regions"))]
    if real:
        parts += ["\n## Region count against resolution on the shared scenes\n",
                  "Empty spaces (6-connected) holding at least 1 % of the empty volume; the"
                  " meshes are open, and the sealed cavities inside them are left out.\n",
                  markdown(real, ("scene", "resolution", "labeling", "regions", "portals")),
                  "\nPlan views at the finest resolution, a horizontal slice at 30 % of the"
                  " grid's height, portals in white:\n"]
        for name in sorted({r["scene"] for r in real}):
            parts.append(" ".join(f"![{name}, {lab}](regions_{name}_{lab}.png)" for lab in LABELINGS) + "\n")
    parts.append(RULE)
    path = os.path.join(out, "regions.md")
    kept = Path(path).read_text() if os.path.exists(path) else ""
    if "<!-- named-spaces: begin -->" in kept:  # bench/named_spaces.py's section stays
        parts.append(kept[kept.index("<!-- named-spaces: begin -->"):])
    with open(path, "w") as fh:
        fh.write("\n".join(parts))


def read_rows(path):
    """The rows of a regions.csv, with numbers as numbers."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k in ("completeness", "purity", "separated", "paired", "dust"):
            r[k] = float(r.get(k, "nan"))
        r["resolution"], r["regions"] = int(r["resolution"]), int(r["regions"])
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="resolutions 64-512 (real scenes 64-256)")
    ap.add_argument("--resolutions", type=int, nargs="+")
    ap.add_argument("--scenes", nargs="+", help="sample scenes to run (default: all)")
    ap.add_argument("--merge", type=float, default=core.DEFAULT_MERGE)
    ap.add_argument("--merges", type=float, nargs="*", default=(0.2, 0.3, 0.4, 0.45, 0.5, 0.6, 0.7),
                    help="merge values to compare (empty: skip)")
    ap.add_argument("--no-real", action="store_true", help="skip Sponza and OpenArena")
    ap.add_argument("--reuse", action="store_true",
                    help="read the sample scenes' rows from OUT/regions.csv instead of computing them; "
                         "with --scenes or --labelings, compute those and read the others")
    ap.add_argument("--labelings", nargs="+", choices=LABELINGS, help="labelings to compute (default: all)")
    ap.add_argument("--out", default=DOCS, help="folder for regions.csv and regions.md (default: docs)")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    t = time.perf_counter()
    full = (64, 96, 128, 192, 256, 384, 512)
    res_list = args.resolutions or (full if args.full else (64, 96, 128, 192))
    shifts, angles = SHIFTS[:2], (1.0,)
    given = argv if argv is not None else sys.argv[1:]
    which = tuple(args.labelings or LABELINGS)
    old = read_rows(os.path.join(args.out, "regions.csv")) if args.reuse else []
    if args.reuse and not (args.scenes or args.labelings):
        rows = old
    else:
        kept = [r for r in old if (args.scenes and r["scene"] not in args.scenes) or r["labeling"] not in which]
        rows = kept + run_samples(res_list, shifts, angles, args.merge, args.scenes, which=which,
                                  done=lambda r: write(kept + r, [], [], given, time.perf_counter() - t, args.out))
    merges = run_merges(args.merges, (64, 96, 128) if not args.full else (64, 96, 128, 192, 256),
                        args.scenes) if args.merges else []
    real = [] if args.no_real else run_real((64, 96, 128, 192, 256) if args.full else (64, 96, 128), args.merge,
                                             out=args.out)
    write(rows, merges, real, given, time.perf_counter() - t, args.out)
    print(markdown(summary(rows), ("scene", "labeling", "resolutions", "completeness", "purity",
                                   "separated", "dust", "regions")))


if __name__ == "__main__":
    main()
