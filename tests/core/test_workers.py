"""core._runtime.workers: the sweeps in worker processes on shared memory give the one-thread
result bit for bit, leave no shared memory behind, and fall back to threads when a worker
cannot start, cannot be reached or fails."""

import os
import signal
import stat
import sys

import numpy as np
import pytest
from same import same_result

import core
import core._runtime.workers as workers
import core.scenes.synthetic
from core._runtime import shared
from core.analysis import distance, opening


@pytest.fixture
def procs(monkeypatch):
    """Processes for grids of any size, as many as asked; a fresh pool, ended afterwards."""
    monkeypatch.setattr(workers, "MIN_VOXELS", 1)
    monkeypatch.setattr(workers, "MAX_WORKERS", 4)
    workers.shutdown()
    monkeypatch.setitem(workers._POOL, "failed", False)
    yield
    workers.shutdown()


def _shm_names():
    return set(os.listdir("/dev/shm")) if os.path.isdir("/dev/shm") else set()


def _made_here(monkeypatch) -> list:
    """The names of the shared-memory blocks this process creates from now on (other processes on
    the machine, another test run say, make and free their own meanwhile)."""
    from multiprocessing import shared_memory
    made, init = [], shared_memory.SharedMemory.__init__

    def spy(self, name=None, create=False, size=0, **kw):
        init(self, name, create, size, **kw)
        if create:
            made.append(self.name.lstrip("/"))
    monkeypatch.setattr(shared_memory.SharedMemory, "__init__", spy)
    return made


@pytest.mark.parametrize("border", ["empty", "solid"])
def test_worker_processes_give_the_one_thread_result(procs, border, monkeypatch):
    made = _made_here(monkeypatch)
    solid = core.scenes.synthetic.two_rooms(36, seed=5, height=30)
    one = core.analyze(solid, border=border, threads=1)
    for t in (2, 3, 4):
        p = workers.pool(t)
        assert p is not None and p.size == t - 1
        tasks = p.tasks
        same_result(one, core.analyze(solid, border=border, threads=t))
        # the distance's groups (at most 3), the opening's three passes, scratch and centres
        assert p.tasks - tasks == min(t, distance.MAX_GROUPS) - 1 + (t - 1) * 5
    assert len(one.portals) > 0
    assert not shared._ARRAYS
    assert made and not set(made) & _shm_names()  # blocks were made, and none is left behind


def test_the_forest_and_the_maps_outlive_the_shared_memory_names(procs):
    solid = core.scenes.synthetic.two_rooms(24, seed=2, height=20)
    res = core.analyze(solid, threads=2)
    ref = core.analyze(solid, threads=1)
    assert not shared._ARRAYS or all(name not in _shm_names() for name in shared._ARRAYS)
    np.testing.assert_array_equal(res.parents, ref.parents)
    res.parents.copy()  # still mapped and readable after the names are gone
    del res


def test_a_dead_worker_makes_the_stage_run_again_on_threads(procs, monkeypatch):
    solid = core.scenes.synthetic.two_rooms(28, seed=4, height=24)
    d = core.chessboard_distance(solid, threads=1)
    ref = core.opening_forest(d, threads=1)
    p = workers.pool(2)
    pid = p.pids()[0]
    os.kill(pid, signal.SIGKILL)
    p._procs[0].wait()
    monkeypatch.setattr(workers, "pool", lambda *a, **k: p)  # hand out the pool with the dead worker
    got = opening.opening_forest(d, threads=2)
    np.testing.assert_array_equal(got.opening, ref.opening)
    np.testing.assert_array_equal(got.forest, ref.forest)
    assert p.broken
    np.testing.assert_array_equal(distance.chessboard_distance(solid, threads=2), d)
    monkeypatch.undo()
    assert not shared._ARRAYS


def test_a_worker_killed_between_analyses_is_started_again(procs):
    solid = core.scenes.synthetic.two_rooms(24, seed=6, height=20)
    ref = core.analyze(solid, threads=1)
    first = workers.pool(2)
    os.kill(first.pids()[0], signal.SIGKILL)
    first._procs[0].wait()
    same_result(ref, core.analyze(solid, threads=2))
    second = workers.pool(2)
    assert second is not first and second.tasks > 0


def test_a_failure_inside_a_worker_is_raised_with_its_traceback(procs):
    p = workers.pool(2)
    with pytest.raises(workers.WorkerError, match="AttributeError"):
        p.run(opening._dilate_task, [(None, None, 3, 0, 1, 1)])
    assert p.broken
    assert workers.pool(2) is not p  # a broken pool is replaced


def test_only_core_functions_and_shared_arrays_go_to_a_worker(procs):
    p = workers.pool(2)
    with pytest.raises(ValueError, match="not a function of the core"):
        p.run(np.add, [()])
    with pytest.raises(ValueError, match="shared memory"):
        p.run(workers.drop_scratch, [(np.zeros(3),)])
    assert not p.broken


def test_no_python_means_threads(procs, monkeypatch):
    monkeypatch.setattr(sys, "executable", "/usr/bin/blender")
    assert workers.pool(2) is None
    solid = core.scenes.synthetic.two_rooms(20, seed=1, height=16)
    same_result(core.analyze(solid, threads=1), core.analyze(solid, threads=2))


@pytest.mark.parametrize("path_entries", [0, 20_000])
def test_a_worker_that_cannot_start_is_given_up_once(procs, monkeypatch, tmp_path, path_entries):
    """A Python that ends at once; with a long sys.path (more than a pipe holds) the first
    message to it meets a broken pipe, which must not escape either."""
    fake = tmp_path / "python3"
    fake.write_text("#!/bin/sh\nexit 3\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setattr(sys, "executable", str(fake))
    monkeypatch.setattr(sys, "path", sys.path + [f"/nowhere/{i:08d}" for i in range(path_entries)])
    assert workers.pool(2) is None
    assert workers._POOL["failed"]
    solid = core.scenes.synthetic.two_rooms(20, seed=1, height=16)
    same_result(core.analyze(solid, threads=1), core.analyze(solid, threads=2))


def test_too_little_shared_memory_means_threads(procs):
    if not os.path.isdir("/dev/shm"):
        pytest.skip("no /dev/shm on this system")
    import shutil
    assert workers.pool(2, nbytes=shutil.disk_usage("/dev/shm").free) is None


def test_one_core_or_one_thread_starts_no_process(procs, monkeypatch):
    assert workers.pool(1) is None
    monkeypatch.setattr(workers, "MAX_WORKERS", 1)
    assert workers.pool(4) is None
    assert workers._POOL["pool"] is None


def test_warm_starts_the_workers_without_waiting_and_extract_uses_them(procs):
    workers.warm(2)
    started = workers._POOL["pool"]
    assert started is not None and started.size == 1
    assert workers.pool(2) is started and started.alive()
    scene = core.scenes.sample_scene("ajar_door")
    ex = core.extract(scene.vertices, scene.triangles, core.Settings(resolution=40, threads=2))
    assert ex.stats["processes"] == 1 and ex.stats["threads"] == 2
    assert workers._POOL["pool"] is started  # the same processes, not new ones


def test_extract_starts_no_process_for_a_fitted_grid_below_the_threshold(procs, monkeypatch):
    """The processes are warmed by the grid the scene fits in, not by resolution**3: a flat scene at
    a resolution whose cube is over the threshold, whose grid is under it, starts none."""
    workers.shutdown()
    scene = core.scenes.sample_scene("ajar_door")  # 7.2 x 11.8 x 2.8 m: the grid is far from a cube
    settings = core.Settings(resolution=60, threads=2)
    monkeypatch.setattr(workers, "MIN_VOXELS", 60 ** 3 - 1)  # resolution**3 would start them
    ex = core.extract(scene.vertices, scene.triangles, settings)
    assert ex.stats["voxels"] < workers.MIN_VOXELS and ex.stats["processes"] == 0
    assert workers._POOL["pool"] is None  # none started, none waiting
    monkeypatch.setattr(workers, "MIN_VOXELS", ex.stats["voxels"])  # the fitted grid at the threshold: used
    assert core.extract(scene.vertices, scene.triangles, settings).stats["processes"] == 1


def test_small_scratch_pieces_in_the_workers_give_the_same_result(procs, monkeypatch):
    """Each process sweeps its slab by pieces of at most _PROC_SCRATCH bytes a voxel: down to one
    row a piece, the result is the one-thread one."""
    solid = core.scenes.synthetic.two_rooms(30, seed=8, height=26)
    one = core.analyze(solid, threads=1)
    monkeypatch.setattr(opening, "_PROC_SCRATCH", 1e-6)
    same_result(one, core.analyze(solid, threads=3))
    assert workers.pool(3).tasks > 0


def test_two_analyses_on_threads_share_the_workers_in_turn(procs):
    import threading
    grids = [core.scenes.synthetic.two_rooms(26, seed=s, height=22) for s in (11, 12)]
    want = [core.analyze(g, threads=1) for g in grids]
    got = [None, None]

    def run(i):
        got[i] = [core.analyze(grids[i], threads=2) for _ in range(3)]

    ts = [threading.Thread(target=run, args=(i,)) for i in (0, 1)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    for w, g in zip(want, got):
        for r in g:
            same_result(w, r)
            assert r.stats["processes"] == 1
    assert shared._ARRAYS  # the results' forests are in shared memory while they live
    del got[:], r, g
    assert not shared._ARRAYS  # and go with them
