"""Seconds per stage of core.analyze for this checkout and another, alternating, with a check
that both give the same results bit for bit.

    python bench/bench_stages.py --other DIR [--resolution 256] [--repeat 3] [--threads 1]
                                 [--scenes two_rooms oa_rpg3dm2 ...]

``DIR`` is another checkout or an unpacked copy of one (``git archive COMMIT | tar -x -C DIR``).
Each measurement is one ``core.analyze`` (default settings, ``--threads`` threads: one by
default; with more, the worker processes are started before the timing) in a fresh process
importing the core of one checkout; the two checkouts take turns ``--repeat`` times, so load
from other work falls on both. The grids are those of ``bench/bench_memory.py``. Every run
prints a SHA-256 of its outputs (D, Ω, the forest, labels, paper labels, region roots, leaf roots, the portals'
pairs, faces and their order, areas, passage radii, centroids and normals, the region graphs,
the hierarchy, counts and dtypes; not the thread and process counts); the table says whether the
two checkouts' digests agree.
Prints one JSON line per run, then a table of the least and most seconds of each stage.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STAGES = ("distance", "opening", "labels", "portals", "hierarchy", "merge")


def digest(res) -> str:
    """SHA-256 of everything the labels, portals and hierarchy stages give."""
    h = hashlib.sha256()

    def put(a):
        import numpy as np
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype}{a.shape}".encode())
        h.update(a.tobytes())

    for a in (res.distance, res.opening, res.parents, res.labels, res.paper_labels, res.region_roots,
              res.leaf_roots):
        put(a)
    for portals in (res.portals, res.leaf_portals):
        for p in portals:
            h.update(repr((p.regions, p.area, p.passage_radius)).encode())
            put(p.faces)
            put(p.centroid)
            put(p.normal)
    for regions in (res.regions, res.leaf_regions):
        h.update(repr(regions).encode())
    tree = res.hierarchy
    for a in (tree.left, tree.right, tree.level, tree.root_opening, tree.voxel_count):
        put(a)
    stats = {k: v for k, v in res.stats.items() if k not in ("seconds", "threads", "processes")}  # results only
    h.update(repr(sorted(stats.items())).encode())
    return h.hexdigest()


def measure(scene: str, resolution: int, threads: int = 1) -> dict:
    """In this process (the checkout on ``sys.path`` first): one analysis, its seconds and digest
    (the worker processes, if any, started before the timing)."""
    import core  # first: bench_memory puts this checkout on the path, the cached core stays
    sys.path.insert(0, str(ROOT / "bench"))
    import worker_probe
    from bench_memory import make_grid

    solid = make_grid(scene, resolution)
    worker_probe.start(threads, solid.size)
    res = core.analyze(solid, threads=threads)
    return {"scene": scene, "resolution": resolution, "core": str(Path(core.__file__).parent.parent),
            "threads": threads, "processes": res.stats.get("processes", 0),
            "seconds": res.stats["seconds"], "digest": digest(res)}


def run_child(checkout: Path, scene: str, resolution: int, threads: int = 1) -> dict:
    code = ("import sys, json; sys.path.insert(0, sys.argv[1]); sys.path.insert(1, sys.argv[2]); "
            "import bench_stages; "
            "print(json.dumps(bench_stages.measure(sys.argv[3], int(sys.argv[4]), int(sys.argv[5]))))")
    cmd = [sys.executable, "-c", code, str(checkout), str(ROOT / "bench"), scene, str(resolution), str(threads)]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=str(checkout))
    if p.returncode != 0:
        return {"scene": scene, "error": (p.stderr.strip().splitlines() or [f"exit {p.returncode}"])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--other", type=Path, required=True, help="another checkout or unpacked copy")
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1, help="core.analyze threads (2 or more: worker processes)")
    ap.add_argument("--scenes", nargs="+", default=["two_rooms", "oa_rpg3dm2", "sponza_crytek_lowpoly"])
    a = ap.parse_args(argv)
    checkouts = {"other": a.other.resolve(), "this": ROOT}
    rows = {}
    for scene in a.scenes:
        for _ in range(a.repeat):
            for name, path in checkouts.items():
                row = run_child(path, scene, a.resolution, a.threads)
                print(json.dumps(dict(row, checkout=name)), flush=True)
                rows.setdefault((scene, name), []).append(row)
    print(f"\n| scene | checkout | {' | '.join(STAGES)} | labels..merge | total | same results |")
    print("|---|---|" + "---|" * (len(STAGES) + 3))
    for scene in a.scenes:
        digests = {r.get("digest") for name in checkouts for r in rows[(scene, name)]}
        for name in checkouts:
            ok = [r for r in rows[(scene, name)] if "seconds" in r]
            if not ok:
                print(f"| {scene} | {name} | {rows[(scene, name)][0].get('error')} |")
                continue
            cells = []
            for s in STAGES:
                v = [r["seconds"].get(s, 0.0) for r in ok]
                cells.append(f"{min(v):.3f}-{max(v):.3f}")
            post = [sum(r["seconds"].get(s, 0.0) for s in STAGES[2:]) for r in ok]
            total = [sum(r["seconds"].get(s, 0.0) for s in STAGES) for r in ok]
            print(f"| {scene} | {name} | {' | '.join(cells)} | {min(post):.3f}-{max(post):.3f} | "
                  f"{min(total):.3f}-{max(total):.3f} | "
                  f"{'yes' if len(digests) == 1 else 'NO'} |")


if __name__ == "__main__":
    main()
