"""Peak memory of core.analyze per voxel, each measurement in a fresh process, against core.budget.

    python bench/bench_memory.py [--resolution 256] [--threads 1 2] [--scenes two_rooms sponza_crytek_lowpoly ...]

For two_rooms the grid is ``core.scenes.synthetic.two_rooms(n, height=n)`` (n³); for a scene of
../shared/scenes, ``core.voxelize`` of its OBJ (``tests/core/scenes.read_obj``) at that
resolution. The peak is the peak resident set (VmHWM, reset through /proc/self/clear_refs
once the grid is made) minus the resident set just before ``core.analyze``, over the voxel
count: every array the result holds is in it, the grid is not. With worker processes (two or
more threads on a grid of ``core.budget.PROCESS_MIN_VOXELS`` or more) their peak private
memory is added (each worker's own peak: the sum bounds what they held at once). ``budget`` is
``core.budget.analysis_bytes(shape, threads, processes)``, what ``core.analyze(max_bytes=...)`` assumes
the run needs (``CORE_BYTES_PER_VOXEL`` a voxel plus the fixed and per-thread parts); the
table shows the peak over it, which must stay at most 1 on every scene.
Linux only (/proc). Prints one JSON line per measurement, then a table.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REAL = ("sponza_crytek_lowpoly", "oa_rpg3dm2", "cornell_box")


def _status_bytes(field: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    raise RuntimeError(field)


def make_grid(scene: str, resolution: int):
    """The bool grid of ``scene`` at ``resolution`` (None if the scene is not there)."""
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(ROOT / "tests" / "core"))
    sys.path.insert(0, str(ROOT / "bench"))
    import core
    if scene == "two_rooms":
        from core.scenes.synthetic import two_rooms
        return two_rooms(resolution, seed=0, height=resolution)
    if scene in core.scenes.SAMPLE_NAMES:  # the product's sample scenes
        s = core.scenes.sample_scene(scene)
        return core.voxelize(s.vertices, s.triangles, resolution=resolution).solid
    from scenes import read_obj, scene_path
    path = scene_path(scene)
    if path is None:
        return None
    vertices, triangles, _ = read_obj(path)
    return core.voxelize(vertices, triangles, resolution=resolution).solid


def measure(scene: str, resolution: int, threads: int) -> dict:
    """In this process: make the grid, then the peak of one core.analyze over it."""
    import gc
    import time
    solid = make_grid(scene, resolution)
    if solid is None:
        return {"scene": scene, "missing": True}
    import worker_probe

    import core
    from core import budget
    group = worker_probe.MemoryGroup()  # before the workers start: they join it
    procs, _ = worker_probe.start(threads, solid.size)
    gc.collect()
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    base = _status_bytes("VmRSS")
    group.reset()
    t = time.perf_counter()
    res = core.analyze(solid, threads=threads)
    seconds = time.perf_counter() - t
    own = _status_bytes("VmHWM") - base
    summed = own + worker_probe.peak_bytes(procs)  # the sum of the two peaks: an upper bound
    together = group.peak()  # all processes at once, where a memory cgroup could be made
    group.close()
    peak = summed if together is None or not procs else together
    need = budget.analysis_bytes(solid.shape, threads, processes=res.stats["processes"])
    return {"scene": scene, "resolution": resolution, "threads": threads, "shape": list(solid.shape),
            "voxels": int(solid.size), "peak_bytes": peak, "bytes_per_voxel": peak / solid.size,
            "own_bytes_per_voxel": own / solid.size, "processes": res.stats["processes"],
            "summed_bytes_per_voxel": summed / solid.size, "measured_together": together is not None,
            "budget_bytes_per_voxel": budget.CORE_BYTES_PER_VOXEL, "seconds": seconds,
            "budget_bytes": need, "peak_over_budget": peak / need,
            "regions": res.stats["regions"], "portals": res.stats["portals"],
            "detached_parts": res.stats["detached_parts"], "reassigned_voxels": res.stats["reassigned_voxels"]}


def run_child(scene: str, resolution: int, threads: int) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", scene,
           "--resolution", str(resolution), "--threads", str(threads)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"scene": scene, "error": (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--scenes", nargs="+", default=["two_rooms", *REAL])
    ap.add_argument("--child", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        print(json.dumps(measure(a.child, a.resolution, a.threads[0])))
        return
    rows = []
    for scene in a.scenes:
        for t in a.threads:
            row = run_child(scene, a.resolution, t)
            print(json.dumps(row), flush=True)
            rows.append(row)
    print("\n| scene | grid | threads | peak B/voxel | budget B/voxel | peak / budget | regions | portals | seconds |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "peak_bytes" in r:
            print(f"| {r['scene']} | {'×'.join(map(str, r['shape']))} | {r['threads']} | "
                  f"{r['bytes_per_voxel']:.1f} | {r['budget_bytes_per_voxel']} | {r['peak_over_budget']:.2f} | "
                  f"{r['regions']} | "
                  f"{r['portals']} | {r['seconds']:.2f} |")
        else:
            print(f"| {r['scene']} | – | – | {r.get('error', 'scene not found')} | | | | | |")
    over = [r["scene"] for r in rows if r.get("peak_over_budget", 0) > 1]
    print("core.budget bounds the peak on every scene" if not over else f"OVER THE BUDGET: {over}")


if __name__ == "__main__":
    main()
