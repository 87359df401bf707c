"""What surrounds the analysis in core.extract: the polygons stage's share of the run, and how
close stats["memory_mb"] comes to the memory the run really takes.

    python bench/bench_extract_share.py [--resolution 256] [--repeat 3] [--threads 2]
                                        [--scenes oa_rpg3dm2 sponza_crytek_lowpoly]

Each run is one core.extract in a fresh process (the scenes of ../shared/scenes, or the product's
samples by name). The memory figure is held against the rise of the process's peak resident set
(Linux: VmHWM of /proc/self/status, reset by clear_refs just before the call). Prints one JSON
line per run, then a table with the least and most of each figure and the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = """
import json, sys
sys.path[:0] = [{root!r}, {tests!r}]
import core
from scenes import read_obj, scene_path

def status(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) * 1024

name = {scene!r}
if name in core.scenes.SAMPLE_NAMES:
    s = core.scenes.sample_scene(name)
    v, f = s.vertices, s.triangles
else:
    v, f, _ = read_obj(scene_path(name))
open("/proc/self/clear_refs", "w").write("5")
before = status("VmRSS:")
ex = core.extract(v, f, core.Settings(resolution={resolution}, threads={threads}))
rise = (status("VmHWM:") - before) / 2**20
s = ex.stats["seconds"]
print(json.dumps({{"scene": name, "seconds": s, "share": s["polygons"] / s["total"],
                  "memory_mb": ex.stats["memory_mb"], "rise_mb": rise, "voxels": ex.stats["voxels"]}}))
"""


def run(scene: str, resolution: int, threads: int) -> dict:
    code = CHILD.format(root=str(ROOT), tests=str(ROOT / "tests" / "core"), scene=scene, resolution=resolution,
                        threads=threads)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if p.returncode != 0:
        return {"scene": scene, "error": (p.stderr.strip().splitlines() or [f"exit {p.returncode}"])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--scenes", nargs="+", default=["oa_rpg3dm2", "sponza_crytek_lowpoly"])
    a = ap.parse_args(argv)
    sys.path[:0] = [str(ROOT), str(ROOT / "tests" / "core")]
    from scenes import scene_path

    import core

    load = os.getloadavg()
    rows = {}
    for _ in range(a.repeat):
        for scene in a.scenes:
            if scene not in core.scenes.SAMPLE_NAMES and scene_path(scene) is None:
                print(json.dumps({"scene": scene, "skipped": "not in ../shared/scenes"}))
                continue
            row = run(scene, a.resolution, a.threads)
            print(json.dumps(row), flush=True)
            if "share" in row:
                rows.setdefault(scene, []).append(row)
    print(f"\nresolution {a.resolution}, {a.threads} threads; load average before {load[0]:.1f}, "
          f"after {os.getloadavg()[0]:.1f} (over {os.cpu_count()} cores)")
    print("| scene | polygons s | total s | polygons share | memory_mb / measured rise |")
    print("|---|---|---|---|---|")
    for scene, got in rows.items():
        def span(f, fmt):
            v = [f(r) for r in got]
            return f"{fmt.format(min(v))}-{fmt.format(max(v))}"
        print(f"| {scene} | {span(lambda r: r['seconds']['polygons'], '{:.3f}')} | "
              f"{span(lambda r: r['seconds']['total'], '{:.2f}')} | {span(lambda r: 100 * r['share'], '{:.1f}')} % | "
              f"{span(lambda r: r['memory_mb'] / r['rise_mb'], '{:.2f}')} |")


if __name__ == "__main__":
    main()
