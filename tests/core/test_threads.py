"""core.analyze(threads=...): the same result, bit for bit, for any thread count, and still
the definitions (brute-force oracles)."""

import grids
import numpy as np
import oracles
import pytest
from same import same_result

import core
import core._runtime.threads
import core._runtime.workers
import core.analysis.centres
import core.analysis.distance
import core.analysis.labeling
import core.analysis.opening
import core.scenes.synthetic
from core._runtime.threads import resolve_threads, slabs


@pytest.fixture(params=["threads", "processes"])
def tiny_slabs(monkeypatch, request):
    """Split even the tiny test grids into one slab per line / plane / voxel chunk, so that
    every threaded path really runs in pieces; the sweeps on threads, or in worker
    processes (as many as asked, whatever the cores)."""
    if request.param == "processes":
        monkeypatch.setattr(core._runtime.workers, "MIN_VOXELS", 1)
        monkeypatch.setattr(core._runtime.workers, "MAX_WORKERS", 8)
    else:
        monkeypatch.setattr(core._runtime.workers, "MIN_VOXELS", 2**62)
    monkeypatch.setattr(core.analysis.opening, "_MIN_LINES", 1)
    monkeypatch.setattr(core.analysis.distance, "_MIN_PLANE", 1)
    monkeypatch.setattr(core.analysis.centres, "_SLAB", 1)
    monkeypatch.setattr(core.analysis.labeling, "_CHUNK", 3)
    monkeypatch.setattr(core._runtime.threads, "MIN_SLAB", 1)


@pytest.mark.parametrize("border", ["empty", "solid"])
def test_any_thread_count_gives_the_one_thread_result(tiny_slabs, border):
    n = 0
    for kind, solid in grids.cases(150, seed=31 if border == "empty" else 32, max_side=9):
        if border == "empty" and not solid.any():
            continue
        one = core.analyze(solid, border=border, threads=1)
        assert one.stats["threads"] == 1
        for t in (2, 3, 7):
            same_result(one, core.analyze(solid, border=border, threads=t))
        n += 1
    assert n > 120


def test_threaded_result_matches_the_oracles(tiny_slabs):
    """With threads the distance, the opening, the forest's rule, Definition 9 and the portals
    are still the definitions (before the connectivity rule, which the labeling tests check)."""
    n = 0
    for kind, solid in grids.cases(180, seed=33):
        if not solid.any():
            continue
        d = core.chessboard_distance(solid, threads=3)
        np.testing.assert_array_equal(d, oracles.distance(solid))
        of = core.opening_forest(d, threads=3)
        om, centres = oracles.opening(d)
        np.testing.assert_array_equal(of.opening, om)
        f = of.forest.reshape(-1)
        root = (om == d).reshape(-1)
        np.testing.assert_array_equal(f[root], np.flatnonzero(root))
        nr = np.flatnonzero(~root)
        assert centres[nr, f[nr]].all()  # Definition 7
        rr = core.region_roots(of.opening, core.forest_roots(of.opening, d))
        fl = core.forest_labeling(of.forest, rr, solid, of.opening)
        np.testing.assert_array_equal(fl.definition_labels, oracles.forest_labels(of.forest, rr, solid))
        res = core.analyze(solid, threads=3)
        got = {p.regions: {tuple(map(int, r)) for r in p.faces} for p in res.portals}
        assert got == oracles.portal_faces(res.labels)
        n += 1
    assert n > 140


def test_lines_swept_by_small_pieces_give_the_whole_sweep(monkeypatch):
    """The opening's passes run each thread's lines in pieces (_CACHE_LINES): pieces of one,
    two and three lines give the result of one piece, on one thread and on three."""
    cases = [s for _, s in grids.cases(60, seed=35, max_side=9) if s.any()]
    whole = [core.analyze(s, threads=1) for s in cases]
    monkeypatch.setattr(core.analysis.opening, "_MIN_LINES", 1)
    for lines in (1, 2, 3):
        monkeypatch.setattr(core.analysis.opening, "_CACHE_LINES", lines)
        for s, w in zip(cases, whole):
            same_result(w, core.analyze(s, threads=1))
            same_result(w, core.analyze(s, threads=3))
    assert len(cases) > 40


def test_a_larger_grid_in_a_few_large_slabs(monkeypatch):
    """A grid of rooms with portals, split as a 512³ grid would be (a few slabs of many lines)."""
    monkeypatch.setattr(core.analysis.opening, "_MIN_LINES", 300)
    monkeypatch.setattr(core.analysis.centres, "_SLAB", 5000)
    monkeypatch.setattr(core.analysis.distance, "_MIN_PLANE", 300)
    solid = core.scenes.synthetic.two_rooms(40, seed=3, height=40)
    one = core.analyze(solid, threads=1)
    same_result(one, core.analyze(solid, threads=2))
    same_result(one, core.analyze(solid, threads=None))
    assert len(one.portals) > 0


def test_the_distance_groups_use_copies_not_the_callers_array(tiny_slabs):
    s = np.zeros((6, 7, 8), bool)
    s[2, 3, 4] = True
    d1 = core.chessboard_distance(s, threads=1)
    for t in (2, 3, 6):
        np.testing.assert_array_equal(core.chessboard_distance(s, threads=t), d1)
    assert not s[0, 0, 0] and s.sum() == 1


@pytest.mark.parametrize("bad", [0, -2, 1.5, "2", True])
def test_a_bad_thread_count_is_refused_in_words(bad):
    with pytest.raises(ValueError, match="threads must be a whole number of at least 1"):
        core.analyze(np.ones((2, 2, 2), bool), threads=bad)


def test_none_means_every_core():
    assert resolve_threads(None) == core._runtime.threads.cpu_count() >= 1
    assert resolve_threads(np.int64(3)) == 3


def test_slabs_cover_the_range_once():
    rng = np.random.default_rng(4)
    for _ in range(200):
        n, t, m = (int(v) for v in rng.integers(1, 40, 3))
        parts = slabs(n, t, m)
        assert parts[0].start == 0 and parts[-1].stop == n
        assert all(a.stop == b.start for a, b in zip(parts, parts[1:]))
        assert len(parts) <= t and (len(parts) == 1 or min(p.stop - p.start for p in parts) >= m)


def test_docstring_examples_run():
    import doctest

    result = doctest.testmod(core._runtime.threads)
    assert result.attempted > 0 and result.failed == 0
