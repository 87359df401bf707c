"""Benchmark of the core on core.scenes.synthetic.two_rooms, against peers measured in the same run.

    python bench/bench_core.py [--sizes 128 256 384] [--peers cpp scipy porespy] [--threads N]

For each size n (grid n x n x n, nothing outside the grid is scene) every measurement
runs in a fresh subprocess:

- core: ``core.analyze`` with its per-stage times (stats["seconds"]) and the peak memory
  of the analysis: the peak resident set (VmHWM, reset through /proc/self/clear_refs
  once the grid is loaded) minus the resident set just before ``analyze``, divided by
  the voxel count. It includes every array the result holds.
- cpp: bench/reference.cpp built with ``g++ -O2`` into bench/_build/: the paper's
  Algorithms 1-2 and a two-pass chessboard chamfer distance, single thread. Its peak is
  the whole process's maximum resident set (getrusage of the child), grid included.
  Its D and Ω must equal the core's; how its forest differs is reported.
- cpp_omp (with cpp): the same source built with ``-fopenmp`` (bench/_build/reference_omp),
  on every core: the lines of Algorithm 1 in parallel, D by plane sweeps (the chamfer's
  raster order is sequential). Its D and Ω must equal the core's too.
- The core runs with ``threads`` = --threads (default: every core, as core.analyze does).
- scipy: ``scipy.ndimage.distance_transform_cdt(metric="chessboard")`` (the distance stage only).
- porespy: ``porespy.filters.local_thickness(method="dt")`` on the empty space
  (Euclidean, not the same metric; the same job as Ω, just timed).

Writes bench/results_core.json and docs/bench_core.md. Peers are optional: a peer that
cannot be imported or built is reported as missing. Nothing here is used by core/ or tests/.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BUILD = ROOT / "bench" / "_build"
SINGLE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                 "NUMBA_NUM_THREADS": "1"}


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo (Linux), else what ``platform`` says."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


# ---- measuring inside a child ---------------------------------------------------------------

def _status_kb(field: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise RuntimeError(field)


def _reset_peak() -> int:
    """Reset VmHWM to the current resident set; return that baseline in bytes."""
    import gc
    gc.collect()
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    return _status_kb("VmRSS") * 1024


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _load_grid(path: Path, shape):
    return np.fromfile(path, np.uint8).reshape(shape).astype(bool)


def child(kind: str, grid: Path, shape, work: Path, threads=None) -> dict:
    sys.path.insert(0, str(ROOT))
    sys.path.insert(0, str(ROOT / "bench"))
    solid = _load_grid(grid, shape)
    if kind == "core":
        import worker_probe

        import core
        group = worker_probe.MemoryGroup()  # before the workers start: they join it
        procs, startup = worker_probe.start(threads, solid.size)
        base = _reset_peak()
        group.reset()
        cpu, wcpu = _cpu(), worker_probe.cpu_seconds(procs)
        res = core.analyze(solid, border="empty", threads=threads)
        cpu, wcpu = _cpu() - cpu, worker_probe.cpu_seconds(procs) - wcpu
        peak = _status_kb("VmHWM") * 1024
        wpeak = worker_probe.peak_bytes(procs)
        together = group.peak() if procs is not None else None
        group.close()
        out = {"seconds": res.stats["seconds"], "cpu_seconds": cpu + wcpu,
               "peak_bytes": together if together is not None else peak - base + wpeak,
               "measured_together": together is not None,
               "parent_peak_bytes": peak - base, "worker_peak_bytes": wpeak,
               "workers": res.stats["processes"], "worker_start_seconds": startup,
               "threads": res.stats["threads"],
               "regions": res.stats["regions"], "portals": res.stats["portals"],
               "reassigned_voxels": res.stats["reassigned_voxels"],
               "detached_parts": res.stats["detached_parts"]}
        np.save(work / "core_D.npy", res.distance)
        np.save(work / "core_O.npy", res.opening)
        np.save(work / "core_F.npy", res.forest)
        return out
    if kind == "scipy":
        from scipy import ndimage
        base = _reset_peak()
        t = time.perf_counter()
        d = ndimage.distance_transform_cdt(~solid, metric="chessboard")
        sec = time.perf_counter() - t
        peak = _status_kb("VmHWM") * 1024
        core_d = np.load(work / "core_D.npy", mmap_mode="r")
        return {"seconds": sec, "peak_bytes": peak - base, "equals_core_distance": bool(np.array_equal(d, core_d))}
    if kind == "porespy":
        import warnings
        warnings.simplefilter("ignore")
        import porespy
        base = _reset_peak()
        t = time.perf_counter()
        lt = porespy.filters.local_thickness(~solid, method="dt")
        sec = time.perf_counter() - t
        peak = _status_kb("VmHWM") * 1024
        return {"seconds": sec, "peak_bytes": peak - base, "version": porespy.__version__,
                "max_radius": float(lt.max())}
    raise ValueError(kind)


def run_child(kind, grid, shape, work, threads=None) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", kind, "--grid", str(grid),
           "--shape", *map(str, shape), "--work", str(work)] + (["--threads", str(threads)] if threads else [])
    env = dict(os.environ, **SINGLE_THREAD)
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        return {"error": (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]}
    return json.loads(p.stdout.strip().splitlines()[-1])


# ---- the C++ yardstick -------------------------------------------------------------------

def build_reference(openmp: bool = False) -> Path | None:
    """The single-thread build, or (``openmp``) the OpenMP one; None without g++ (or OpenMP)."""
    src = ROOT / "bench" / "reference.cpp"
    exe = BUILD / ("reference_omp" if openmp else "reference")
    BUILD.mkdir(parents=True, exist_ok=True)
    if exe.exists() and exe.stat().st_mtime >= src.stat().st_mtime:
        return exe
    cxx = shutil.which("g++")
    if cxx is None:
        return None
    flags = ["-fopenmp"] if openmp else []
    p = subprocess.run([cxx, "-O2", "-std=c++17", *flags, "-o", str(exe), str(src)], capture_output=True, text=True)
    if p.returncode != 0:
        if openmp:  # a compiler without OpenMP: the peer is reported missing
            return None
        raise RuntimeError(p.stderr)
    return exe


def run_reference_measured(exe, grid, shape, work, trees=False, threads=1) -> dict:
    """Run the yardstick; return its timings and its own peak resident set (os.wait4)."""
    cmd = [str(exe), *map(str, shape), str(grid), str(work)] + (["--trees"] if trees else [])
    out_path = work / ("cpp_trees.json" if trees else "cpp.json")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    with open(out_path, "w") as fout:
        p = subprocess.Popen(cmd, stdout=fout, stderr=subprocess.PIPE, env=env)
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        return {"error": p.stderr.read().decode().strip()}
    res = json.loads(out_path.read_text())
    res["peak_bytes"] = usage.ru_maxrss * 1024
    res["cpu_seconds"] = usage.ru_utime + usage.ru_stime
    return res


# ---- comparisons in the parent (memory-mapped, chunked) ----------------------------------

def _definition7_violations(forest, opening, distance, solid, chunk=1 << 22) -> int:
    """Empty voxels where ``forest`` breaks Definition 7, given Ω and D (see tests/core)."""
    shape = solid.shape
    bad = 0
    f, o, d, s = (a.reshape(-1) for a in (forest, opening, distance, solid))
    for lo in range(0, f.size, chunk):
        hi = min(f.size, lo + chunk)
        own = np.arange(lo, hi)
        p = np.asarray(f[lo:hi], np.int64)
        pc = np.unravel_index(p, shape)
        xc = np.unravel_index(own, shape)
        cheb = np.max([np.abs(a - b) for a, b in zip(pc, xc)], axis=0)
        dp = np.asarray(d)[p].astype(np.int64)
        om = np.asarray(o[lo:hi], np.int64)
        root = om == np.asarray(d[lo:hi], np.int64)
        ok = np.where(root, p == own, (p != own) & (dp == om) & (cheb < dp))
        bad += int((~ok & ~np.asarray(s[lo:hi])).sum())
    return bad


def _tree_roots(forest):
    r = np.array(forest, np.int64).reshape(-1)
    while True:
        nxt = r[r]
        if np.array_equal(nxt, r):
            return r
        r = nxt


def disconnected_trees(forest, solid):
    """(trees whose voxels are not 6-connected, all trees) of a forest, over E."""
    import cc3d
    roots = _tree_roots(forest)
    lab = np.where(solid.reshape(-1), 0, roots + 1).reshape(solid.shape).astype(np.uint32)
    parts = cc3d.connected_components(lab, connectivity=6)
    e = ~solid
    pairs = np.unique(parts[e].astype(np.int64) * (lab.max() + 1) + lab[e])
    per_root = np.unique(pairs % (lab.max() + 1), return_counts=True)[1]
    return int((per_root > 1).sum()), int(per_root.size)


def _labels_from(forest, work, solid) -> dict:
    """What the core's labeling does with the paper's forest (same roots, other parents)."""
    import core
    opening = np.load(work / "core_O.npy")
    distance = np.load(work / "core_D.npy")
    forest = np.array(forest)
    rr = core.region_roots(opening, core.forest_roots(opening, distance))
    fl = core.forest_labeling(forest, rr, solid, opening)
    return {"regions": int(fl.labels.max()), "detached_parts": fl.detached_parts,
            "reassigned_voxels": fl.reassigned_voxels}


def compare(work, solid, shape) -> dict:
    cd = np.load(work / "core_D.npy", mmap_mode="r")
    co = np.load(work / "core_O.npy", mmap_mode="r")
    cf = np.load(work / "core_F.npy", mmap_mode="r")
    pd = np.memmap(work / "D.raw", np.uint16, "r", shape=shape)
    po = np.memmap(work / "O.raw", np.uint16, "r", shape=shape)
    pf = np.memmap(work / "F.raw", np.int64, "r", shape=shape)
    e = ~solid
    differ = int((np.asarray(cf)[e] != np.asarray(pf)[e]).sum())
    return {
        "distance_equal": bool(np.array_equal(cd, pd)),
        "opening_equal": bool(np.array_equal(co, po)),
        "forest_parents_differ": differ,
        "forest_parents_differ_fraction": differ / int(e.sum()),
        "core_forest_def7_violations": _definition7_violations(cf, co, cd, solid),
        "cpp_forest_def7_violations": _definition7_violations(pf, co, cd, solid),
    }


# ---- the run -----------------------------------------------------------------------------

def _best(runs, total):
    """The run with the smallest total time (the least disturbed on a shared machine)."""
    good = [r for r in runs if "error" not in r]
    if not good:
        return runs[0]
    best = dict(min(good, key=total))
    best["repeats"] = len(runs)
    best["all_totals"] = [total(r) for r in good]
    return best


def bench_size(n, peers, exe, seed=0, repeat=1, threads=None, exe_omp=None) -> dict:
    sys.path.insert(0, str(ROOT))
    from core.scenes.synthetic import two_rooms
    solid = two_rooms(n, seed=seed, height=n)  # n³, as the issue asks
    shape = solid.shape
    work = BUILD / f"n{n}"
    work.mkdir(parents=True, exist_ok=True)
    grid = work / "grid.raw"
    solid.astype(np.uint8).tofile(grid)
    row = {"n": n, "shape": list(shape), "voxels": int(solid.size), "empty_voxels": int((~solid).sum())}
    print(f"[{n}] core ...", flush=True)
    row["core"] = _best([run_child("core", grid, shape, work, threads) for _ in range(repeat)],
                        lambda r: sum(r["seconds"].values()))
    if "cpp" in peers:
        if exe is None:
            row["cpp"] = {"error": "g++ not found"}
        else:
            print(f"[{n}] cpp ...", flush=True)
            row["cpp"] = _best([run_reference_measured(exe, grid, shape, work) for _ in range(repeat)],
                               lambda r: r["distance"] + r["opening"])
            if "error" not in row["cpp"] and "error" not in row["core"]:
                row["cpp"].update(compare(work, solid, shape))
            if n == min(SIZES):
                t = run_reference_measured(exe, grid, shape, work, trees=True)
                row["cpp"]["trees"] = {k: t.get(k) for k in ("roots", "disconnected_trees", "extra_parts")}
                pf = np.memmap(work / "F.raw", np.int64, "r", shape=shape)
                cf = np.load(work / "core_F.npy", mmap_mode="r")
                row["cpp"]["trees"]["python_check"] = disconnected_trees(pf, solid)
                row["core"]["trees"] = dict(zip(("disconnected_trees", "roots"), disconnected_trees(cf, solid)))
                row["cpp"]["labels_from_paper_forest"] = _labels_from(pf, work, solid)
        if exe_omp is not None:
            print(f"[{n}] cpp_omp ...", flush=True)
            row["cpp_omp"] = _best([run_reference_measured(exe_omp, grid, shape, work, threads=os.cpu_count())
                                    for _ in range(repeat)], lambda r: r["distance"] + r["opening"])
            if "error" not in row["cpp_omp"] and "error" not in row["core"]:
                c = compare(work, solid, shape)
                row["cpp_omp"].update({k: c[k] for k in ("distance_equal", "opening_equal")})
    for peer in ("scipy", "porespy"):
        if peer in peers:
            print(f"[{n}] {peer} ...", flush=True)
            row[peer] = run_child(peer, grid, shape, work)
    for f in work.iterdir():
        if f.suffix in (".raw", ".npy"):
            f.unlink()
    return row


def _total(core_row) -> float:
    return sum(core_row["seconds"].values())


def summarize(rows) -> dict:
    by = {r["n"]: r for r in rows}
    s = {}
    ok = [r for r in rows if "error" not in r["core"]]
    if len(ok) >= 2:
        a, b = ok[0], ok[-1]
        vr = b["voxels"] / a["voxels"]
        tr = _total(b["core"]) / _total(a["core"])
        s["core_growth"] = {"from": a["n"], "to": b["n"], "voxel_ratio": vr, "time_ratio": tr,
                            "exponent": math.log(tr) / math.log(vr)}
        if all("cpu_seconds" in r["core"] for r in (a, b)):
            tc = b["core"]["cpu_seconds"] / a["core"]["cpu_seconds"]
            s["core_growth_cpu"] = {"time_ratio": tc, "exponent": math.log(tc) / math.log(vr)}
        if all("error" not in r.get("cpp", {"error": 1}) for r in (a, b)):
            ct = (b["cpp"]["distance"] + b["cpp"]["opening"]) / (a["cpp"]["distance"] + a["cpp"]["opening"])
            s["cpp_growth"] = {"time_ratio": ct, "exponent": math.log(ct) / math.log(vr)}
            if all("distance_cpu" in r["cpp"] for r in (a, b)):
                cc = ((b["cpp"]["distance_cpu"] + b["cpp"]["opening_cpu"])
                      / (a["cpp"]["distance_cpu"] + a["cpp"]["opening_cpu"]))
                s["cpp_growth_cpu"] = {"time_ratio": cc, "exponent": math.log(cc) / math.log(vr)}
    ref = by.get(256) or ok[len(ok) // 2]
    if "error" not in ref.get("cpp", {"error": 1}):
        cpp = ref["cpp"]["distance"] + ref["cpp"]["opening"]
        s["core_total_vs_cpp"] = {"n": ref["n"], "ratio": _total(ref["core"]) / cpp}
        if "distance_cpu" in ref["cpp"]:
            s["core_total_vs_cpp_cpu_time"] = {
                "n": ref["n"], "ratio": ref["core"]["cpu_seconds"] / (ref["cpp"]["distance_cpu"] + ref["cpp"]["opening_cpu"])}
        s["core_D_plus_opening_vs_cpp"] = {
            "n": ref["n"], "ratio": (ref["core"]["seconds"]["distance"] + ref["core"]["seconds"]["opening"]) / cpp}
    if "error" not in ref.get("cpp_omp", {"error": 1}):
        omp = ref["cpp_omp"]["distance"] + ref["cpp_omp"]["opening"]
        s["core_total_vs_cpp_omp"] = {"n": ref["n"], "ratio": _total(ref["core"]) / omp,
                                      "threads": ref["cpp_omp"].get("threads")}
    s["peak_bytes_per_voxel"] = {r["n"]: r["core"]["peak_bytes"] / r["voxels"] for r in ok}
    s["core_D_vs_scipy_cdt"] = {r["n"]: r["core"]["seconds"]["distance"] / r["scipy"]["seconds"]
                                for r in ok if "seconds" in r.get("scipy", {})}
    return s


def _fmt(x, nd=3):
    return "—" if x is None else f"{x:.{nd}f}"


def markdown(result) -> str:
    rows, s = result["rows"], result["summary"]
    L = ["| n | grid | voxels | core D | core Ω+forest | core labels | core portals | core total | "
         "core peak B/voxel | C++ D | C++ Ω+forest | C++ peak B/voxel | OpenMP C++ D+Ω+forest | scipy cdt | "
         "PoreSpy local_thickness |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c, p = r["core"], r.get("cpp", {})
        sc, ps_ = r.get("scipy", {}), r.get("porespy", {})
        sec = c.get("seconds", {})
        om = r.get("cpp_omp", {})
        L.append("| {} | {} | {:,} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |".format(
            r["n"], "×".join(map(str, r["shape"])), r["voxels"],
            _fmt(sec.get("distance")), _fmt(sec.get("opening")), _fmt(sec.get("labels")),
            _fmt(sec.get("portals")), _fmt(sum(sec.values()) if sec else None),
            _fmt(c["peak_bytes"] / r["voxels"], 1) if "peak_bytes" in c else "—",
            _fmt(p.get("distance")), _fmt(p.get("opening")),
            _fmt(p["peak_bytes"] / r["voxels"], 1) if "peak_bytes" in p else "—",
            _fmt(om["distance"] + om["opening"]) if "distance" in om else "—",
            _fmt(sc.get("seconds")), _fmt(ps_.get("seconds"))))
    L.append("")
    threads = sorted({r["core"].get("threads") for r in rows if "threads" in r["core"]})
    L.append(f"Times in seconds (wall clock; the core on {threads or '?'} thread(s), the C++ on one, "
             "the OpenMP C++ on every core). Ratios:")
    L.append("")
    if "core_total_vs_cpp" in s:
        L.append(f"- core D+Ω+forest+labels+portals vs C++ D+Ω+forest at {s['core_total_vs_cpp']['n']}³-class grid: "
                 f"**{s['core_total_vs_cpp']['ratio']:.2f}×** (goal: ≤ 1.0×); core D+Ω+forest alone: "
                 f"{s['core_D_plus_opening_vs_cpp']['ratio']:.2f}×"
                 + (f"; in CPU time, total vs C++: {s['core_total_vs_cpp_cpu_time']['ratio']:.2f}×"
                    if "core_total_vs_cpp_cpu_time" in s else ""))
    if "core_growth" in s:
        g = s["core_growth"]
        L.append(f"- time growth {g['from']}→{g['to']}: core ×{g['time_ratio']:.1f} for ×{g['voxel_ratio']:.0f} voxels "
                 f"(exponent {g['exponent']:.2f}; 1.00 = linear)"
                 + (f"; C++ ×{s['cpp_growth']['time_ratio']:.1f} (exponent {s['cpp_growth']['exponent']:.2f})"
                    if "cpp_growth" in s else ""))
    if "core_growth_cpu" in s:
        L.append(f"- the same in CPU time: core ×{s['core_growth_cpu']['time_ratio']:.1f} "
                 f"(exponent {s['core_growth_cpu']['exponent']:.2f})"
                 + (f"; C++ ×{s['cpp_growth_cpu']['time_ratio']:.1f} (exponent {s['cpp_growth_cpu']['exponent']:.2f})"
                    if "cpp_growth_cpu" in s else ""))
    if "core_total_vs_cpp_omp" in s:
        o = s["core_total_vs_cpp_omp"]
        L.append(f"- core total vs OpenMP C++ D+Ω+forest ({o['threads']} threads) at {o['n']}³: **{o['ratio']:.2f}×** "
                 "(goal: ≤ 2.0×); OpenMP C++ D+Ω+forest per size: "
                 + ", ".join(f"{r['n']}: {r['cpp_omp']['distance'] + r['cpp_omp']['opening']:.3f} s"
                             for r in rows if "distance" in r.get("cpp_omp", {})))
    L.append("- CPU seconds of the whole analysis (core) / of D+Ω+forest (C++): "
             + ", ".join(f"{r['n']}: {r['core']['cpu_seconds']:.2f} / "
                         f"{r['cpp']['distance_cpu'] + r['cpp']['opening_cpu']:.2f}"
                         for r in rows if "cpu_seconds" in r["core"] and "distance_cpu" in r.get("cpp", {})))
    with_ps = [r for r in rows if "seconds" in r.get("porespy", {})]
    if with_ps:
        L.append("- PoreSpy local_thickness vs core total: "
                 + ", ".join(f"{r['n']}: {r['porespy']['seconds'] / _total(r['core']):.1f}×" for r in with_ps))
    L.append("- core peak bytes per voxel: " + ", ".join(f"{n}: {v:.1f}" for n, v in s["peak_bytes_per_voxel"].items())
             + " (target ≤ 24)")
    with_workers = [r for r in rows if r["core"].get("workers")]
    if with_workers:
        L.append("- worker processes: " + ", ".join(
            f"{r['n']}: {r['core']['workers']} (started in {r['core']['worker_start_seconds']:.2f} s before the "
            f"timing; peak {r['core']['parent_peak_bytes'] / r['voxels']:.1f} B/voxel here + "
            f"{r['core']['worker_peak_bytes'] / r['voxels']:.1f} in the workers, each at its own moment)"
            for r in with_workers)
            + "; the peak above is "
            + ("of all the processes at once (a memory cgroup of their own)"
               if all(r["core"].get("measured_together") for r in with_workers) else
               "the sum of the two peaks (an upper bound: they fall in different stages)")
            + "; the CPU seconds include the workers'")
    if s.get("core_D_vs_scipy_cdt"):
        L.append("- core D time / scipy cdt time: " + ", ".join(f"{n}: {v:.2f}×" for n, v in s["core_D_vs_scipy_cdt"].items()))
    return "\n".join(L)


SIZES = [128, 256, 384]


def main(argv=None):
    global SIZES
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=SIZES)
    ap.add_argument("--peers", nargs="*", default=["cpp", "scipy", "porespy"])
    ap.add_argument("--repeat", type=int, default=3,
                    help="runs of core and C++ per size, best kept (the largest size runs once)")
    ap.add_argument("--json", default=str(ROOT / "bench" / "results_core.json"))
    ap.add_argument("--md", default=str(ROOT / "docs" / "bench_core.md"))
    ap.add_argument("--threads", type=int, default=None, help="core.analyze threads (default: every core)")
    ap.add_argument("--porespy-max", type=int, default=None,
                    help="run PoreSpy only up to this size (it takes 4-5 minutes alone at 384)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--grid", help=argparse.SUPPRESS)
    ap.add_argument("--shape", type=int, nargs=3, help=argparse.SUPPRESS)
    ap.add_argument("--work", help=argparse.SUPPRESS)
    ap.add_argument("--render", action="store_true",
                    help="only rewrite the table and docs from an existing --json file")
    a = ap.parse_args(argv)
    if a.render:
        result = json.loads(Path(a.json).read_text())
        result["summary"] = summarize(result["rows"])
        Path(a.json).write_text(json.dumps(result, indent=1))
        table = markdown(result)
        print(table)
        write_doc(Path(a.md), table, result)
        return
    if a.child:
        print(json.dumps(child(a.child, Path(a.grid), tuple(a.shape), Path(a.work), a.threads)))
        return
    SIZES = sorted(a.sizes)
    exe = build_reference() if "cpp" in a.peers else None
    exe_omp = build_reference(openmp=True) if "cpp" in a.peers else None
    t0 = time.time()
    load_at_start = os.getloadavg()
    def peers_at(n):
        return [p for p in a.peers if p != "porespy" or a.porespy_max is None or n <= a.porespy_max]

    rows = [bench_size(n, peers_at(n), exe, repeat=a.repeat if n < max(SIZES) or len(SIZES) == 1 else 1,
                       threads=a.threads, exe_omp=exe_omp) for n in SIZES]
    import numpy
    versions = {"python": platform.python_version(), "numpy": numpy.__version__}
    from importlib import metadata
    for dist in ("connected-components-3d", "scipy", "porespy"):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:  # a missing peer is reported, not fatal
            versions[dist] = None
    result = {
        "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
        "machine": {"cpu": cpu_model(), "cores": os.cpu_count(),
                    "loadavg_at_start": load_at_start, "loadavg_at_end": os.getloadavg()},
        "versions": versions, "seconds_total": time.time() - t0,
        "rows": rows, "summary": summarize(rows),
    }
    Path(a.json).write_text(json.dumps(result, indent=1))
    table = markdown(result)
    print(table)
    md = Path(a.md)
    md.parent.mkdir(parents=True, exist_ok=True)
    write_doc(md, table, result)


def write_doc(md: Path, table: str, result: dict) -> None:
    """Replace the measured block of docs/bench_core.md, keeping the hand-written text around it."""
    start, end = "<!-- measured:start -->", "<!-- measured:end -->"
    rows = result["rows"]
    extra = []
    for r in rows:
        t = r.get("cpp", {}).get("trees")
        if t:
            extra.append(f"- trees of the forest that are not 6-connected at {r['n']}³ class "
                         f"({'×'.join(map(str, r['shape']))}): paper's scans (C++) "
                         f"{t['disconnected_trees']:,} of {t['roots']:,}; core's forest "
                         f"{r['core']['trees']['disconnected_trees']:,} of {r['core']['trees']['roots']:,}")
            lp = r["cpp"].get("labels_from_paper_forest")
            if lp:
                extra.append(f"- labels at {r['n']}: with the core's forest {r['core']['regions']} regions, "
                             f"{r['core']['detached_parts']} detached parts, {r['core']['reassigned_voxels']:,} voxels "
                             f"reassigned; with the paper's forest {lp['regions']} regions, {lp['detached_parts']} "
                             f"detached parts, {lp['reassigned_voxels']:,} voxels reassigned")
        p = r.get("cpp", {})
        if "distance_equal" in p:
            extra.append(f"- {r['n']}: C++ D == core D: {p['distance_equal']}, C++ Ω == core Ω: "
                         f"{p['opening_equal']}, forest parents differ on "
                         f"{100 * p['forest_parents_differ_fraction']:.1f} % of empty voxels; "
                         f"Definition 7 violations: core {p['core_forest_def7_violations']}, "
                         f"C++ {p['cpp_forest_def7_violations']}")
        sc = r.get("scipy", {})
        if "equals_core_distance" in sc:
            extra.append(f"- {r['n']}: scipy cdt == core D: {sc['equals_core_distance']}")
    block = (f"{start}\nMeasured {result['date_utc']} UTC on {result['machine']['cores']} cores of "
             f"\"{result['machine']['cpu']}\" "
             f"(load average at the start {', '.join(f'{x:.1f}' for x in result['machine'].get('loadavg_at_start', ()))}, "
             f"at the end {', '.join(f'{x:.1f}' for x in result['machine']['loadavg_at_end'])}; "
             f"the machine was shared), versions {result['versions']}.\n\n{table}\n\n" + "\n".join(extra) + f"\n{end}")
    text = md.read_text() if md.exists() else f"# Core benchmark\n\n{start}\n{end}\n"
    if start in text and end in text:
        text = text[:text.index(start)] + block + text[text.index(end) + len(end):]
    else:
        text += "\n" + block + "\n"
    md.write_text(text)


if __name__ == "__main__":
    main()
