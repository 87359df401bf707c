"""Speed-up of core.analyze from 1 to N threads, and of the OpenMP C++ reference, in one run.

    python bench/bench_threads.py [--size 256] [--threads 1 2] [--repeat 3]

On ``core.synthetic.two_rooms(n, height=n)``. Each repetition runs, in fresh processes and
in this order, the core with each thread count, the single-thread C++ reference and its
OpenMP build on one thread and on every core (bench/bench_core.py builds both), so that the machine's load
weighs on all of them alike; the load average is recorded before and after each
repetition. Reported per repetition: seconds of each, the core's speed-up over its own one
thread run of that repetition, the OpenMP build's speed-up over its own one-thread run (what
compiled code of the same algorithm gains from the cores of this machine), the ratios core / C++ and core / OpenMP C++, and each run's
CPU use (CPU seconds over wall seconds: 2.0 = both cores busy throughout; on a machine
others load, a low figure says the threads waited for a core, not that they had no work). Quote the
least flattering repetition, and the load with it.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT))

import bench_core  # noqa: E402  (the children, the reference builds and runs)


def one_repetition(grid, shape, work, threads, exe, exe_omp) -> dict:
    rep = {"load_before": os.getloadavg()}
    for t in threads:
        r = bench_core.run_child("core", grid, shape, work, t)
        rep[f"core_{t}"] = sum(r["seconds"].values()) if "seconds" in r else None
        if rep[f"core_{t}"]:  # CPU seconds over wall seconds: 2.0 would be both cores busy all along
            rep[f"core_{t}_cpu_use"] = r["cpu_seconds"] / rep[f"core_{t}"]
    for name, path, t in (("cpp", exe, 1), ("cpp_omp_1", exe_omp, 1), ("cpp_omp", exe_omp, os.cpu_count())):
        if path is not None:
            r = bench_core.run_reference_measured(path, grid, shape, work, threads=t)
            rep[name] = r["distance"] + r["opening"] if "distance" in r else None
            if rep[name]:
                rep[f"{name}_cpu_use"] = (r["distance_cpu"] + r["opening_cpu"]) / rep[name]
    rep["load_after"] = os.getloadavg()
    if rep.get("cpp_omp_1") and rep.get("cpp_omp"):  # compiled code's own gain from the cores
        rep["cpp_omp_speedup"] = rep["cpp_omp_1"] / rep["cpp_omp"]
    one = rep.get(f"core_{threads[0]}")
    for t in threads[1:]:
        if one and rep.get(f"core_{t}"):
            rep[f"speedup_{threads[0]}_to_{t}"] = one / rep[f"core_{t}"]
    best = min(rep[f"core_{t}"] for t in threads if rep.get(f"core_{t}"))
    for name in ("cpp", "cpp_omp"):
        if rep.get(name):
            rep[f"core_vs_{name}"] = best / rep[name]
    return rep


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    from core.scenes.synthetic import two_rooms
    solid = two_rooms(a.size, seed=0, height=a.size)
    work = bench_core.BUILD / f"threads_n{a.size}"
    work.mkdir(parents=True, exist_ok=True)
    grid = work / "grid.raw"
    solid.astype(np.uint8).tofile(grid)
    exe, exe_omp = bench_core.build_reference(), bench_core.build_reference(openmp=True)
    reps = []
    for _ in range(a.repeat):
        rep = one_repetition(grid, solid.shape, work, a.threads, exe, exe_omp)
        print(json.dumps(rep), flush=True)
        reps.append(rep)
    for f in work.iterdir():
        f.unlink()
    key = f"speedup_{a.threads[0]}_to_{a.threads[-1]}"
    ups = [r[key] for r in reps if key in r]
    if not ups:
        print("no speed-up measured (a run failed)")
        return
    worst = min((r for r in reps if key in r), key=lambda r: r[key])
    print(f"\n{a.size}³, {os.cpu_count()} cores: core {a.threads[0]} -> {a.threads[-1]} threads, speed-up per "
          f"repetition {', '.join(f'{u:.2f}x' for u in ups)}; least flattering {worst[key]:.2f}x, load average "
          f"{worst['load_before'][0]:.1f} before it and {worst['load_after'][0]:.1f} after")
    omp = [r["cpp_omp_speedup"] for r in reps if "cpp_omp_speedup" in r]
    if omp:
        print(f"the OpenMP C++ reference, 1 -> {os.cpu_count()} threads of the same build, per repetition: "
              f"{', '.join(f'{u:.2f}x' for u in omp)} (what compiled code gains from the cores here)")

if __name__ == "__main__":
    main()
