"""The core alone, without Blender: analyse the ajar-door grid, write results and a picture.

    python -m tools.core_demo --out out/core_demo
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

import core
from core.io.picture import label_slice, write_png
from core.scenes import samples


def run(out: pathlib.Path) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    scene = samples.ajar_door()
    # the paper's Fig. 5 grid: 0.1 m voxels over the building's box, 72 x 118 x 28
    grid = core.voxelize(scene.vertices, scene.triangles, voxel_size=0.1, padding=0)
    t = time.perf_counter()
    res = core.analyze(grid, border="solid")
    seconds = time.perf_counter() - t
    summary = {
        "scene": "ajar door (core.scenes.samples.ajar_door, 0.1 m voxels)",
        "shape": list(grid.shape),
        "seconds": round(seconds, 3),
        "stage_seconds": {k: round(v, 4) for k, v in res.stats["seconds"].items()},
        "regions": [{"label": r.label, "voxels": r.voxel_count, "root_opening": r.root_opening,
                     "neighbours": {str(k): v for k, v in r.neighbours.items()}} for r in res.regions],
        "portals": [{"regions": list(p.regions), "faces": p.face_count, "area": p.area} for p in res.portals],
        "opening_regions": int(res.opening_labels.max()),
        "reassigned_voxels": res.stats["reassigned_voxels"],
    }
    (out / "analysis.json").write_text(json.dumps(summary, indent=1))
    z = grid.shape[2] // 3
    write_png(out / "labels_slice.png", label_slice(res.labels, 2, z, res.portals, scale=6))
    return summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/core_demo", type=pathlib.Path)
    a = ap.parse_args(argv)
    s = run(a.out)
    print(f"ajar door {tuple(s['shape'])}: {len(s['regions'])} regions, {len(s['portals'])} portals "
          f"({s['opening_regions']} opening regions) in {s['seconds']} s")
    print(f"wrote {a.out / 'analysis.json'} and {a.out / 'labels_slice.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
