"""The fuzz tier: thousands of seeded random small meshes through ``core.voxelize`` and
``core.analyze`` (tests/core/fuzz_cases.py), in a child process with a time cap per case.

Every case must end in a result that keeps the invariants below, or in a ValueError or
TypeError whose message a Blender user can read; never another exception, a timeout, a hang
or a crash of the process. Triangles with a non-finite corner may be refused (the mesh gets a
ValueError) or skipped and counted (``skipped_triangles``): either is accepted, silently
dropping them is not. ``OPENPORTALS_FUZZ_SEED`` and ``OPENPORTALS_FUZZ_CASES`` change the seed
and the number of cases; a failing case is replayed with
``python tests/core/fuzz_worker.py SEED I I+1``.
"""

import collections
import json
import os
import select
import subprocess
import sys
import time

import numpy as np
import pytest
from fuzz_cases import MESH_KINDS

import core

HERE = os.path.dirname(os.path.abspath(__file__))
WORKER = os.path.join(HERE, "fuzz_worker.py")
SEED = int(os.environ.get("OPENPORTALS_FUZZ_SEED", "20261216"))
CASES = int(os.environ.get("OPENPORTALS_FUZZ_CASES", "4000"))
CAP_S = 10.0  # per case (SIGALRM in the worker); a hang in C code is caught by the silence below
SILENCE_S = CAP_S + 30.0
#: messages of NumPy's or Python's own internals: an error that reached the user unexplained
INTERNAL = ("could not be broadcast", "out of bounds for axis", "cannot reshape", "object of type",
            "unsupported operand", "not supported between instances", "has no attribute", "NoneType",
            "setting an array element", "only integer scalar arrays", "cannot convert float", "Traceback",
            "invalid literal", "index is out of bounds", "must be real number", "ufunc")


def _lines(proc, silence):
    """The worker's output lines as they come (read unbuffered, so waiting on the pipe never
    misses a line already read); a final None if it fell silent for ``silence`` seconds after
    its first line (or ``SILENCE_S`` before it: the start-up, imports on a loaded machine)."""
    fd, buf, seen = proc.stdout.fileno(), b"", False
    while True:
        while b"\n" in buf:
            line, buf = buf.split(b"\n", 1)
            seen = True
            yield line
        ready, _, _ = select.select([fd], [], [], silence if seen else SILENCE_S)
        if not ready:
            yield None
            return
        chunk = os.read(fd, 1 << 16)
        if not chunk:
            return
        buf += chunk


def _run_chunk(start, stop, silence=SILENCE_S, env=None):
    """Outcomes of cases start..stop-1 from one worker process, the case it was on when it died
    (None if it finished) and how it died (None, "hang" or "exit N")."""
    proc = subprocess.Popen([sys.executable, WORKER, str(SEED), str(start), str(stop), str(CAP_S)],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, cwd=HERE, env=env, bufsize=0)
    rows, started = [], None
    for line in _lines(proc, silence):
        if line is None:  # silent for too long: a hang that SIGALRM could not interrupt
            proc.kill()
            proc.wait()
            return rows, started, "hang"
        doc = json.loads(line)
        if "start" in doc:
            started = doc["start"]
        else:
            rows.append(doc)
            started = None
    code = proc.wait()
    return rows, started, (None if code == 0 and started is None else f"exit {code}")


@pytest.fixture(scope="module")
def outcomes():
    t0 = time.monotonic()
    rows, dead, start = [], [], 0
    while start < CASES:
        got, at, death = _run_chunk(start, min(CASES, start + 1000))
        rows += got
        if death is not None:  # the process crashed or hung on case `at`: record it, go on after it
            dead.append((at, death))
            start = (at if at is not None else start) + 1
        else:
            start = min(CASES, start + 1000)
    return rows, dead, time.monotonic() - t0


def test_every_case_ends_in_a_result_or_a_clear_error(outcomes):
    rows, dead, seconds = outcomes
    assert not dead, f"the worker crashed or hung on cases {dead} (seed {SEED})"
    assert len(rows) == CASES
    bad = [r for r in rows if r["outcome"] not in ("result", "ValueError", "TypeError")]
    assert not bad, f"{len(bad)} cases ended otherwise, e.g. {bad[:3]} (seed {SEED})"
    unclear = [r for r in rows if r["outcome"] != "result" and
               (len(r["message"]) < 15 or any(p in r["message"] for p in INTERNAL))]
    assert not unclear, f"{len(unclear)} unclear messages, e.g. {[(r['i'], r['message']) for r in unclear[:3]]}"
    by = collections.Counter(r["outcome"] for r in rows)
    kinds = collections.Counter(r["kind"] for r in rows)
    print(f"\nfuzz: {CASES} cases (seed {SEED}) in {seconds:.1f} s: {dict(by)}; slowest case "
          f"{max(r['seconds'] for r in rows):.2f} s; cases with NumPy warnings "
          f"{sum(bool(r.get('warnings')) for r in rows)}")
    # the generator exercises both ends and every kind (else the tier would test little)
    assert set(kinds) == set(MESH_KINDS)
    assert by["result"] > 0.2 * CASES and by["ValueError"] + by["TypeError"] > 0.2 * CASES


def test_results_keep_the_invariants(outcomes):
    rows, _, _ = outcomes
    broken = [(r["i"], r["violations"]) for r in rows if r["violations"]]
    assert not broken, f"{len(broken)} results break invariants, e.g. {broken[:3]} (seed {SEED})"
    analysed = [r for r in rows if r["outcome"] == "result"]
    assert analysed and all(r["stage"] == "analyze" for r in analysed)


def test_results_are_deterministic(outcomes):
    """The same case twice gives the same outcome: replaying a reported seed means something."""
    rows, _, _ = outcomes
    again, _, death = _run_chunk(0, 200)
    assert death is None
    assert [(r["outcome"], r.get("message"), r.get("skipped")) for r in again] == \
           [(r["outcome"], r.get("message"), r.get("skipped")) for r in rows[:200]]


@pytest.mark.parametrize("sabotage,death,outcome", [("crash", "exit -11", None), ("hang", "hang", None),
                                                    ("raise", None, "other")])
def test_the_harness_sees_crashes_hangs_and_stray_exceptions(sabotage, death, outcome):
    env = dict(os.environ, OPENPORTALS_FUZZ_SABOTAGE=f"{sabotage}:3")
    rows, at, died = _run_chunk(0, 6, silence=8.0, env=env)  # a case takes milliseconds
    assert died == death
    if death:
        assert at == 3 and len(rows) == 3
    else:
        assert at is None and len(rows) == 6 and rows[3]["outcome"] == outcome and rows[3]["error_type"] == "IndexError"


def test_nan_corners_are_refused_or_skipped_and_counted():
    """One NaN vertex used by 4 of 14 triangles: a ValueError naming NaN, or those 4 skipped."""
    v = np.array([np.where([i & 4, i & 2, i & 1], 1.0, 0.0) for i in range(8)] + [[0.5, 0.5, np.nan]])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    t = [tri for a, b, c, d in quads for tri in ((a, b, c), (a, c, d))] + [[8, 0, 1], [8, 1, 3], [8, 3, 2], [8, 2, 0]]
    try:
        grid = core.voxelize(v, t, resolution=8)
    except ValueError as exc:
        assert "NaN" in str(exc), exc
        return
    assert grid.skipped_triangles == 4 and grid.solid.any()
