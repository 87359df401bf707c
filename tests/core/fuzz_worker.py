"""Run fuzz cases in this process, one JSON line per event, for tests/core/test_fuzz.py.

    python tests/core/fuzz_worker.py SEED START STOP [CAP_SECONDS]

For each case ``START <= i < STOP`` (tests/core/fuzz_cases.py) it prints ``{"start": i}``, then
calls ``core.voxelize`` and, on a grid, ``core.analyze``, and prints the outcome: ``result``,
``ValueError`` or ``TypeError`` (with the message), or ``other`` (any other exception: a bug),
or ``timeout`` (over CAP_SECONDS, by SIGALRM), with the invariants a result broke. A crash or a
hang shows in the parent as a ``start`` line with no outcome after it. The address space is
capped (4 GB), so a runaway allocation is a MemoryError here, not a swapping machine.
"""

import json
import os
import resource
import signal
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))

from fuzz_cases import case  # noqa: E402

import core  # noqa: E402


class CaseTimeout(BaseException):
    """Raised by SIGALRM: the case ran over its cap (BaseException: no ``except Exception`` eats it)."""


def _alarm(_sig, _frame):
    raise CaseTimeout()


def grid_violations(grid, n_triangles, n_nonfinite, kw):
    """What a returned VoxelGrid must satisfy whatever the triangle policy."""
    bad = []
    s = grid.solid
    if not isinstance(s, np.ndarray) or s.dtype != bool or s.ndim != 3 or min(s.shape) < 1:
        bad.append(f"solid is {type(s).__name__} {getattr(s, 'dtype', '?')} {getattr(s, 'shape', '?')}")
        return bad
    if tuple(grid.shape) != s.shape:
        bad.append(f"shape {grid.shape} != solid.shape {s.shape}")
    if np.asarray(grid.origin).shape != (3,) or not np.isfinite(grid.origin).all():
        bad.append(f"origin {grid.origin}")
    if not (np.isfinite(grid.voxel_size) and grid.voxel_size > 0):
        bad.append(f"voxel_size {grid.voxel_size}")
    if not 0 <= grid.skipped_triangles <= n_triangles:
        bad.append(f"skipped_triangles {grid.skipped_triangles} not in 0..{n_triangles}")
    if grid.skipped_triangles < n_nonfinite:  # a non-finite triangle covers nothing: skipped, counted
        bad.append(f"{n_nonfinite} triangles have non-finite corners but only {grid.skipped_triangles} were skipped")
    if not kw.get("fill") and grid.filled_voxels != 0:
        bad.append(f"filled_voxels {grid.filled_voxels} without fill")
    res = kw.get("resolution")
    if res is not None and kw.get("bounds") is None:
        pad = int(kw.get("padding", 1))
        if max(s.shape) > res + 2 * pad + 1:
            bad.append(f"shape {s.shape} longer than resolution {res} + padding")
    return bad


def analysis_violations(res, solid):
    """What a returned AnalysisResult must satisfy: labels, regions and portal faces agree."""
    bad = []
    lab = np.asarray(res.labels)
    if lab.shape != solid.shape:
        return [f"labels shape {lab.shape} != {solid.shape}"]
    if (lab[solid] != 0).any():
        bad.append("a scene voxel has a region label")
    n = int(lab.max()) if lab.size else 0
    if (~solid).any() and (lab[~solid] < 1).any():
        bad.append("an empty voxel has no region")
    if len(res.regions) != n:
        bad.append(f"{len(res.regions)} regions but labels go to {n}")
    for p in res.portals:
        a, b = p.regions
        if not 1 <= a < b <= n:
            bad.append(f"portal regions {p.regions} with {n} regions")
            continue
        f = np.asarray(p.faces)
        i = f[:, :3]
        j = i + np.eye(3, dtype=i.dtype)[f[:, 3]]
        pair = np.sort(np.c_[lab[tuple(i.T)], lab[tuple(j.T)]], axis=1)
        if not (pair == [a, b]).all():
            bad.append(f"portal {p.regions}: a face is not between those two regions")
    return bad


def _nonfinite_triangles(v, t):
    try:
        v, t = np.asarray(v, float), np.asarray(t)
        if t.ndim != 2 or v.ndim != 2 or t.dtype.kind not in "iu" or t.min() < 0 or t.max() >= len(v):
            return 0
        return int((~np.isfinite(v[t]).all(axis=(1, 2))).sum())
    except (TypeError, ValueError):
        return 0


def _sabotage(i):
    """OPENPORTALS_FUZZ_SABOTAGE=crash:I, hang:I or raise:I: misbehave on case I, so the tests
    can show that the harness sees a crash, a hang in C code and a stray exception."""
    what, _, at = os.environ.get("OPENPORTALS_FUZZ_SABOTAGE", "").partition(":")
    if not at or int(at) != i:
        return
    if what == "crash":
        os.kill(os.getpid(), signal.SIGSEGV)
    if what == "hang":
        signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGALRM])  # as a C loop that never returns
        time.sleep(3600)
    if what == "raise":
        raise IndexError("index 7 is out of bounds for axis 0 with size 3")


def run_case(seed, i):
    kind, v, t, kw, border = case(seed, i)
    out = {"i": i, "kind": kind, "stage": "voxelize", "violations": []}
    n_tri = len(t) if np.ndim(t) == 2 else 0
    try:
        _sabotage(i)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            grid = core.voxelize(v, t, **kw)
        out["warnings"] = sorted({f"{w.category.__name__}: {w.message}" for w in caught})
        out["violations"] += grid_violations(grid, n_tri, _nonfinite_triangles(v, t), kw)
        out["skipped"] = int(grid.skipped_triangles)
        out["stage"] = "analyze"
        res = core.analyze(grid.solid, border=border)
        out["violations"] += analysis_violations(res, grid.solid)
        out["outcome"] = "result"
    except (ValueError, TypeError) as exc:
        out["outcome"], out["error_type"], out["message"] = type(exc).__name__, type(exc).__name__, str(exc)
    except CaseTimeout:
        out["outcome"] = "timeout"
    except Exception as exc:  # noqa: BLE001 - the point of the fuzz: any other exception is a bug
        out["outcome"], out["error_type"], out["message"] = "other", type(exc).__name__, str(exc)[:500]
    return out


def main(argv):
    seed, start, stop = (int(a) for a in argv[:3])
    cap = float(argv[3]) if len(argv) > 3 else 10.0
    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
    signal.signal(signal.SIGALRM, _alarm)
    for i in range(start, stop):
        print(json.dumps({"start": i}), flush=True)
        t0 = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, cap)
        try:
            out = run_case(seed, i)
        except CaseTimeout:  # the alarm fired outside the try of run_case (case generation)
            out = {"i": i, "outcome": "timeout", "violations": []}
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        out["seconds"] = round(time.perf_counter() - t0, 4)
        print(json.dumps(out), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
