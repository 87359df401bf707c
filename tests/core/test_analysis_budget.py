"""core.analyze(max_bytes=...): refused before allocating, in words; and core.budget bounds the
peak that a real scene's analysis reaches (measured in a fresh process)."""

import json
import math
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from scenes import scene_path

import core
from core import budget
from core._runtime import memory

ROOT = Path(__file__).resolve().parents[2]


def _refusal(shape, max_bytes, threads=1):
    huge = np.broadcast_to(np.array(False), shape)  # a grid that holds no memory
    with pytest.raises(ValueError) as err:
        core.analyze(huge, max_bytes=max_bytes, threads=threads)
    return str(err.value)


def test_a_grid_over_max_bytes_is_refused_before_anything_is_allocated():
    shape = (2000, 1400, 1000)  # 2.8 G voxels: a copy alone would take 2.8 GB
    t = time.perf_counter()
    msg = _refusal(shape, 4 * 10**9)
    assert time.perf_counter() - t < 1.0
    assert budget.format_bytes(budget.analysis_bytes(shape)) in msg
    assert "max_bytes = 4.0 GB" in msg and "2000 x 1400 x 1000" in msg
    fits = int(msg.split("fits has ")[1].split()[0])
    # the largest resolution of the same proportions that fits, and not one voxel less
    ok = budget.grid_shape(shape, max(shape) / fits)
    over = budget.grid_shape(shape, max(shape) / (fits + 1))
    assert budget.analysis_bytes(ok) <= 4 * 10**9 < budget.analysis_bytes(over)
    assert f"({' x '.join(map(str, ok))})" in msg
    core.analyze(np.pad(np.zeros((2, 2, 2), bool), 1, constant_values=True), max_bytes=budget.analysis_bytes((4, 4, 4)),
                 threads=1)


def test_the_refusal_counts_the_threads():
    shape = (64, 64, 64)
    need1, need4 = budget.analysis_bytes(shape, 1), budget.analysis_bytes(shape, 4)
    assert need4 > need1
    solid = np.zeros(shape, bool)
    solid[0] = True
    core.analyze(solid, max_bytes=need1, threads=1)
    assert "needs about" in _refusal(shape, need1, threads=4)


def test_not_even_one_voxel_fits():
    assert "not even a one-voxel grid fits" in _refusal((10, 10, 10), 1000)


@pytest.mark.parametrize("bad", [0, -5, "1 GB", True, float("nan")])
def test_a_bad_max_bytes_is_refused_in_words(bad):
    with pytest.raises(ValueError, match="max_bytes must be a positive number of bytes"):
        core.analyze(np.ones((2, 2, 2), bool), max_bytes=bad)


def test_the_default_is_a_share_of_the_available_memory(monkeypatch):
    monkeypatch.setattr(budget, "available_bytes", lambda: 40 * 10**6)
    assert budget.default_analysis_max_bytes() == int(40 * 10**6 * budget.AVAILABLE_SHARE)
    msg = _refusal((200, 200, 200), None)
    assert "the memory budget = 30.0 MB (75% of the memory available now)" in msg
    monkeypatch.setattr(budget, "available_bytes", lambda: None)  # no /proc/meminfo
    assert budget.default_analysis_max_bytes() == budget.DEFAULT_MAX_BYTES


@pytest.mark.skipif(not Path("/proc/meminfo").exists(), reason="no /proc/meminfo on this system")
def test_available_memory_is_read_from_proc_meminfo():
    info = dict(line.split(":", 1) for line in Path("/proc/meminfo").read_text().splitlines())
    total = int(info["MemTotal"].split()[0]) * 1024
    avail = budget.available_bytes()
    assert 0 < avail <= total


# ---- the budget bounds the measured peak of a real scene ---------------------------------

CHILD = textwrap.dedent("""
    import gc, json, sys
    sys.path[:0] = [{root!r}, {tests!r}]
    import core
    from core.scenes.obj import read_obj
    v, t, _ = read_obj({path!r})
    solid = core.voxelize(v, t, resolution={res}).solid
    del v, t
    def status(field):
        for line in open("/proc/self/status"):
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    from core._runtime import workers
    procs = None
    if {processes}:  # worker processes even for this grid, started before the peak is reset
        workers.MIN_VOXELS, workers.MAX_WORKERS = 1, {threads}
        procs = workers.pool({threads})
        procs.run(workers.peak_memory, [()] * procs.size)
    gc.collect()
    open("/proc/self/clear_refs", "w").write("5")  # the peak from here on
    base = status("VmRSS")
    res = core.analyze(solid, threads={threads})
    workers_peak = sum(procs.run(workers.peak_memory, [()] * procs.size)) if procs else 0
    print(json.dumps({{"shape": solid.shape, "peak": status("VmHWM") - base + workers_peak,
                      "processes": res.stats["processes"], "regions": res.stats["regions"]}}))
""")


def _measured_peak(path, res, threads, processes=False):
    code = CHILD.format(root=str(ROOT), tests=str(ROOT / "tests" / "core"), path=str(path), res=res,
                        threads=threads, processes=processes)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not Path("/proc/self/clear_refs").exists(), reason="needs Linux /proc to measure the peak")
@pytest.mark.parametrize("name", ["oa_rpg3dm2", "sponza_crytek_lowpoly"])
@pytest.mark.parametrize("threads, processes", [(1, False), (2, False), (2, True)])
def test_the_budget_bounds_the_peak_of_a_real_scene(name, threads, processes):
    """A mid-size grid (resolution 192, 1.9-3.8 M voxels) of a real scene with hundreds of regions:
    the peak resident set of the analysis stays within core.budget, and the budget is not so
    loose that it would refuse grids that fit. With a worker process, its own peak is added
    (the sum of the two peaks: they fall in different stages, so the true peak is lower)."""
    path = scene_path(name)
    if path is None:
        pytest.skip(f"the shared scene {name} is not there (../shared/scenes beside the checkout)")
    got = _measured_peak(path, 192, threads, processes)
    assert got["processes"] == (1 if processes else 0)
    need = budget.analysis_bytes(got["shape"], threads, processes=got["processes"])
    assert got["regions"] > 100
    assert got["peak"] <= need, (got, need)
    # (0.6 until the labels were repaired in place: Sponza on one thread now peaks at 0.598)
    assert got["peak"] >= 0.55 * need, (got, need)
    assert math.prod(got["shape"]) > 1_500_000


def test_docstring_examples_run():
    import doctest

    result = doctest.testmod(budget)
    assert result.attempted > 0 and result.failed == 0


def test_small_pages_turns_numpys_huge_page_hint_off_inside_and_restores_it():
    """core.analyze runs inside memory.small_pages: NumPy's madvise hint is off within the
    block (even when it was on) and back as it was after, also after an error."""
    toggle = memory._HUGEPAGES
    if toggle is None:
        pytest.skip("this NumPy has no _set_madvise_hugepage switch")
    before = toggle(True)
    try:
        with pytest.raises(RuntimeError), memory.small_pages():
            inside = toggle(False)  # the state inside, put back unchanged
            toggle(inside)
            raise RuntimeError("stop")
        after = toggle(True)
    finally:
        toggle(before)
    assert inside is False and after is True


def test_small_pages_nested_restores_the_hint_when_the_last_block_leaves():
    """Two analyses at once (nested blocks, as two threads would be): the hint stays off until
    the outer block leaves, then comes back as it was before the first."""
    toggle = memory._HUGEPAGES
    if toggle is None:
        pytest.skip("this NumPy has no _set_madvise_hugepage switch")
    before = toggle(True)
    try:
        with memory.small_pages():
            with memory.small_pages():
                pass
            between = toggle(False)  # the state after the inner block left
            toggle(between)
        after = toggle(True)
    finally:
        toggle(before)
    assert between is False and after is True



KEPT_CHILD = textwrap.dedent("""
    import json, resource, sys
    sys.path.insert(0, {root!r})
    import numpy as np
    from core._runtime import memory

    def faults():  # minor page faults of making, writing and freeing a fresh 64 MB array
        before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        a = np.ones(64 << 20, np.uint8)
        del a
        return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before

    got = {{}}
    with memory.small_pages():  # 4 KiB pages, as inside core.analyze
        faults()
        got["outside"] = faults()
        with memory.kept_pages():
            with memory.kept_pages():  # nested, as two analyses on threads
                faults()
                got["kept"] = faults()
            got["kept_outer"] = faults()
            memory.release_free_memory()
            got["kept_released"] = faults()
            memory.release_free_memory(force=True)
            got["kept_forced"] = faults()
        got["after"] = faults()
    print(json.dumps(got))
""")


@pytest.mark.skipif(memory._MALLOPT is None or not Path("/proc/self/status").exists(),
                    reason="glibc on Linux only: elsewhere kept_pages changes nothing")
def test_kept_pages_reuses_freed_arrays_pages_until_the_last_block_leaves():
    """Inside memory.kept_pages (core.analyze runs in it) a freed 64 MB array's pages serve the
    next array without faulting in again, also after a plain release_free_memory; a forced
    release gives them back, and once the outer block leaves every array faults its pages anew."""
    thp = Path("/sys/kernel/mm/transparent_hugepage/enabled")
    if thp.exists() and "[always]" in thp.read_text():
        pytest.skip("transparent huge pages always on: fresh arrays fault by 2 MB, the counts say little")
    out = subprocess.run([sys.executable, "-c", KEPT_CHILD.format(root=str(ROOT))], capture_output=True,
                         text=True, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    pages = (64 << 20) // 4096
    for key in ("outside", "kept_forced", "after"):
        assert got[key] > 0.9 * pages, (key, got)
    for key in ("kept", "kept_outer", "kept_released"):
        assert got[key] < 0.05 * pages, (key, got)


RISE_CHILD = textwrap.dedent("""
    import json, sys
    sys.path.insert(0, {root!r})
    import core

    def status(key):
        for line in open("/proc/self/status"):
            if line.startswith(key):
                return int(line.split()[1]) * 1024

    scene = core.scenes.sample_scene("house")
    open("/proc/self/clear_refs", "w").write("5")  # the peak resident set starts again from here
    before = status("VmRSS:")
    ex = core.extract(scene.vertices, scene.triangles, core.Settings(resolution={resolution},
                                                                     space={space!r}))
    print(json.dumps({{"estimate": ex.stats["memory_mb"], "rise": (status("VmHWM:") - before) / 2**20}}))
""")


@pytest.mark.skipif(not Path("/proc/self/clear_refs").exists(), reason="Linux only: the peak is read from /proc")
@pytest.mark.parametrize("resolution", [160, 224])
@pytest.mark.parametrize("space", ["all", "reachable"])
def test_the_memory_figure_is_within_a_fifth_of_the_measured_rise(resolution, space):
    """stats["memory_mb"] is what the run costs: within 20 % of the rise of the resident set's peak,
    with every empty voxel modelled or the sealed pockets left out (fewer pages are then touched)."""
    out = subprocess.run([sys.executable, "-c", RISE_CHILD.format(root=str(ROOT), resolution=resolution, space=space)],
                         capture_output=True, text=True, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert 0.8 <= got["estimate"] / got["rise"] <= 1.2, got
