"""How core.analyze grows with the grid, against the compiled reference in the same run.

    python bench/bench_scaling.py [--sizes 128 192 256 384 512] [--scenes two_rooms oa_rpg3dm2]
                                  [--threads 1] [--out docs]

For each scene and size, in a fresh process: ``core.analyze`` at its default settings (wall
and CPU seconds, ``threads`` = --threads, 1 by default so that it compares with the
single-thread reference), then ``bench/reference.cpp`` (single thread, ``g++ -O2``: the
paper's D, Ω and forest) on the same grid. ``two_rooms`` is
``core.scenes.synthetic.two_rooms(n, height=n)``; a scene of ../shared/scenes is voxelized at
resolution n. The growth exponent is the least-squares slope of log(seconds) against
log(voxels) over all sizes (1 = linear). Writes docs/scaling.md (the table) and
docs/scaling.png (the chart, matplotlib), and prints the table. The machine's load average
is recorded at each measurement: on a shared machine the wall seconds vary with it, the CPU
seconds much less.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
from bench_core import BUILD, build_reference, run_reference_measured  # noqa: E402
from bench_memory import make_grid  # noqa: E402

SIZES = (128, 192, 256, 384, 512)
SCENES = ("two_rooms", "oa_rpg3dm2")


def child(grid: Path, shape, threads: int) -> dict:
    """In this process: one core.analyze of the grid; wall, CPU and stage seconds (the worker
    processes, if any, started before and their CPU seconds counted)."""
    import resource
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(ROOT / "bench"))
    import worker_probe

    import core
    solid = np.fromfile(grid, np.uint8).reshape(shape).astype(bool)
    procs, _ = worker_probe.start(threads, solid.size)

    def cpu():
        r = resource.getrusage(resource.RUSAGE_SELF)
        return r.ru_utime + r.ru_stime + worker_probe.cpu_seconds(procs)

    c, t = cpu(), time.perf_counter()
    res = core.analyze(solid, threads=threads)
    return {"seconds": time.perf_counter() - t, "cpu_seconds": cpu() - c, "stages": res.stats["seconds"],
            "regions": res.stats["regions"], "processes": res.stats["processes"]}


def measure(scene: str, n: int, threads: int, exe, env=None) -> dict | None:
    solid = make_grid(scene, n)
    if solid is None:
        return None
    work = BUILD / "scaling"
    work.mkdir(parents=True, exist_ok=True)
    grid = work / "grid.raw"
    solid.astype(np.uint8).tofile(grid)
    row = {"scene": scene, "n": n, "shape": list(solid.shape), "voxels": int(solid.size)}
    del solid
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", str(grid), "--shape",
           *map(str, row["shape"]), "--threads", str(threads)]
    row["load"] = os.getloadavg()[0]
    p = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1", **(env or {})))
    if p.returncode != 0:
        raise RuntimeError(p.stderr)
    row["core"] = json.loads(p.stdout.strip().splitlines()[-1])
    if exe is not None:
        ref = run_reference_measured(exe, grid, row["shape"], work)
        # its own stage clocks: the process's CPU time would add reading the grid and writing D, Ω, F
        row["cpp"] = {"seconds": ref["distance"] + ref["opening"],
                      "cpu_seconds": ref["distance_cpu"] + ref["opening_cpu"]}
    for f in work.iterdir():
        if f.suffix == ".raw":
            f.unlink()
    return row


def exponent(rows, peer: str, key: str) -> float:
    """Least-squares slope of log(seconds) against log(voxels)."""
    pts = [(r["voxels"], r[peer][key]) for r in rows if peer in r]
    if len(pts) < 2:
        return float("nan")
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def table(rows, scenes) -> str:
    out = ["| scene | resolution | grid | M voxels | load | core s | core CPU s | C++ s | C++ CPU s | "
           "core / C++ (wall) | core / C++ (CPU) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c, p = r["core"], r.get("cpp")
        ratio = (f"{c['seconds'] / p['seconds']:.2f} | {c['cpu_seconds'] / p['cpu_seconds']:.2f}"
                 if p else "– | –")
        out.append(f"| {r['scene']} | {r['n']} | {'×'.join(map(str, r['shape']))} | {r['voxels'] / 1e6:.1f} | "
                   f"{r['load']:.1f} | {c['seconds']:.2f} | {c['cpu_seconds']:.2f} | "
                   f"{p['seconds'] if p else float('nan'):.2f} | {p['cpu_seconds'] if p else float('nan'):.2f} | "
                   f"{ratio} |")
    out += ["", "| scene | exponent, core wall | core CPU | C++ wall | C++ CPU |", "|---|---|---|---|---|"]
    for s in scenes:
        sub = [r for r in rows if r["scene"] == s]
        if sub:
            out.append(f"| {s} | " + " | ".join(f"{exponent(sub, peer, key):.2f}" for peer, key in
                                                 (("core", "seconds"), ("core", "cpu_seconds"),
                                                  ("cpp", "seconds"), ("cpp", "cpu_seconds"))) + " |")
    return "\n".join(out)


def chart(rows, scenes, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for s, colour in zip(scenes, ("tab:blue", "tab:orange", "tab:green", "tab:red")):
        sub = [r for r in rows if r["scene"] == s]
        if not sub:
            continue
        v = [r["voxels"] for r in sub]
        for peer, style, name in (("core", "-o", "core.analyze"), ("cpp", "--s", "C++ reference")):
            if all(peer in r for r in sub):
                ax.plot(v, [r[peer]["cpu_seconds"] for r in sub], style, color=colour,
                        label=f"{s}, {name} (exponent {exponent(sub, peer, 'cpu_seconds'):.2f})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("voxels")
    ax.set_ylabel("CPU seconds (one thread)")
    ax.set_title("core.analyze (default settings) and the compiled D+Ω+forest")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    ap.add_argument("--scenes", nargs="+", default=list(SCENES))
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default=str(ROOT / "docs"))
    ap.add_argument("--no-hugepage", action="store_true",
                    help="run the core with NUMPY_MADVISE_HUGEPAGE=0 (no transparent huge pages for its arrays)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--shape", type=int, nargs=3, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        print(json.dumps(child(Path(a.child), a.shape, a.threads)))
        return
    exe = build_reference()
    rows = []
    for scene in a.scenes:
        for n in a.sizes:
            row = measure(scene, n, a.threads, exe, {"NUMPY_MADVISE_HUGEPAGE": "0"} if a.no_hugepage else None)
            if row is not None:
                print(json.dumps(row), flush=True)
                rows.append(row)
    text = table(rows, a.scenes)
    print(text)
    out = Path(a.out)
    name = "scaling_no_hugepage" if a.no_hugepage else "scaling"
    (out / f"{name}.json").write_text(json.dumps(rows, indent=1) + "\n")
    chart(rows, a.scenes, out / f"{name}.png")
    print(f"wrote {out / name}.json and .png")


if __name__ == "__main__":
    main()
