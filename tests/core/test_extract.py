"""core.extract and core.Settings, the one pipeline call; the PLY and JSON exports round trip."""

import numpy as np
import pytest

import core
from core import io as exchange


def box(lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    v = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    f = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6),
         (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return v, np.array(f)


@pytest.fixture(scope="module")
def extraction():
    parts = [box((0, 0, 0), (4, 2, 2)), box((1.95, 0, 0), (2.05, 0.8, 2)), box((1.95, 1.2, 0), (2.05, 2, 2))]
    vs, ts, o = [], [], 0
    for v, f in parts:
        vs.append(v)
        ts.append(f + o)
        o += len(v)
    return core.extract(np.concatenate(vs), np.concatenate(ts), core.Settings(resolution=40, border="solid"))


def test_ply_round_trip(extraction, tmp_path):
    p = exchange.write_ply(tmp_path / "p.ply", extraction)
    d = exchange.read_ply(p)
    ng = extraction.portal_ngons
    assert [len(f) for f in d["faces"]] == ng.sizes.tolist()  # the n-gons, in order
    assert np.allclose(d["vertices"][np.concatenate(d["faces"])], ng.vertices, atol=1e-5)
    pairs = {i: p.regions for i, p in enumerate(extraction.portals)}
    for pid, a, b in zip(d["portal_id"], d["region_a"], d["region_b"]):
        assert pairs[int(pid)] == (a, b)
    vs2 = extraction.grid.voxel_size ** 2
    for i, p in enumerate(extraction.portals):
        assert d["area"][d["portal_id"] == i].sum() == pytest.approx(p.area * vs2, rel=1e-5)


def test_json_round_trip(extraction, tmp_path):
    d = exchange.read_json(exchange.write_json(tmp_path / "g.json", extraction))
    assert set(d) >= {"regions", "portals", "grid"}
    g = d["grid"]
    assert g["shape"] == list(extraction.grid.shape)
    assert g["voxel_size"] == pytest.approx(extraction.grid.voxel_size)
    assert np.allclose(g["origin"], extraction.grid.origin)
    assert [r["label"] for r in d["regions"]] == [r.label for r in extraction.regions]
    vs = extraction.grid.voxel_size
    for r, R in zip(d["regions"], extraction.regions):
        assert r["volume"] == pytest.approx(R.voxel_count * vs ** 3)
        assert {int(k) for k in r["neighbours"]} == set(R.neighbours)
    for p, P in zip(d["portals"], extraction.portals):
        assert tuple(p["regions"]) == P.regions
        area = 0.0
        for ring, axis in zip(p["polygons"], p["polygon_axes"]):  # simple polygons on an axis plane
            ring = np.array(ring)
            assert ring.shape[1] == 3 and len(ring) >= 4 and np.ptp(ring[:, axis]) < 1e-9
            x, y = (ring[:, a] for a in range(3) if a != axis)
            area += 0.5 * abs(x @ np.roll(y, -1) - y @ np.roll(x, -1))
        assert area == pytest.approx(p["area"])
    with pytest.raises(ValueError):
        (tmp_path / "x.json").write_text('{"schema": "other"}')
        exchange.read_json(tmp_path / "x.json")


def test_bad_input_is_reported():
    v, t = box((0, 0, 0), (1, 1, 1))
    with pytest.raises(ValueError, match="zero area"):
        core.extract(np.zeros((3, 3)), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError, match="no triangles"):
        core.extract(v, np.zeros((0, 3), int))
    with pytest.raises(ValueError, match="memory budget"):
        core.extract(v, t, core.Settings(resolution=400, max_bytes=16 * 2**20))


@pytest.mark.parametrize("kw, message", [
    ({"border": "outside"}, "border"), ({"labeling": "paper"}, "labeling"), ({"resolution": 0}, "1 to 32767"),
    ({"resolution": 2.5}, "resolution"), ({"voxel_size": 0.0}, "positive length"),
    ({"voxel_size": float("nan")}, "positive length"), ({"narrowest_opening": -1.0}, "narrowest opening"),
    ({"max_bytes": 0}, "memory budget"), ({"padding": -1}, "padding"),
    ({"bounds": ((0, 0, 0), (1, 1, 0))}, "flat"), ({"seeds": ((0, 0),)}, "seeds"), ({"threads": 0}, "threads"),
])
def test_settings_are_checked_where_they_are_made(kw, message):
    with pytest.raises(ValueError, match=message):
        core.Settings(**kw)


def test_skipped_triangles_are_counted_not_dropped_silently():
    v, t = box((0, 0, 0), (1, 1, 1))
    v = np.vstack([v, [[np.nan, 0, 0]]])
    t = np.vstack([t, [[0, 1, 8], [1, 2, 8], [0, 0, 1]]])
    ex = core.extract(v, t, core.Settings(resolution=8))
    assert ex.stats["skipped_triangles"] == 3 and ex.stats["non_finite_triangles"] == 2
    assert "2 with NaN" in ex.stats["skipped"] and "1 of zero area" in ex.stats["skipped"]


def test_narrowest_opening_picks_the_resolution_that_keeps_it_open():
    v, t = box((0, 0, 0), (10, 4, 2))
    ex = core.extract(v, t, core.Settings(narrowest_opening=0.5))
    assert max(ex.grid.shape) == core.suggest_resolution([10, 4, 2], 0.5, voxels_across=3) + 2
    assert ex.grid.voxel_size <= 0.5 / 3 + 1e-12


def test_progress_and_cancel():
    v, t = box((0, 0, 0), (1, 1, 1))
    seen = []
    core.extract(v, t, core.Settings(resolution=8), progress=lambda s, f: seen.append(s))
    assert seen == ["voxelize", "analyze", "polygons"]
    with pytest.raises(core.Cancelled):
        core.extract(v, t, core.Settings(resolution=8), cancelled=lambda: True)


def test_job_runs_in_a_thread_and_cancels():
    v, t = box((0, 0, 0), (1, 1, 1))
    job = core.Job(v, t, core.Settings(resolution=16))
    assert job.wait(60) and job.error is None
    assert job.result.stats["shape"] == [18, 18, 18] and job.stage == "polygons"
    job = core.Job(v, t, core.Settings(resolution=16))
    job.cancel()
    assert job.wait(60) and job.result is None and job.error is None
    job = core.Job(v, t, core.Settings(resolution=3000, max_bytes=10 * 2**20))
    assert job.wait(60) and isinstance(job.error, ValueError)


def test_ply_writes_and_reads_polygons_of_any_corner_count(tmp_path):
    """An L-shaped portal patch is one hexagon: the PLY keeps it whole, beside a quad."""
    from types import SimpleNamespace
    hexagon = [[0, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0], [1, 2, 0], [0, 2, 0]]
    quad = [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
    ng = core.io.NGons(np.array(hexagon + quad, float), np.array([6, 4]), np.array([2, 2], np.int8),
                       np.array([1, 1], np.int8), np.array([1, 0], np.int32), np.array([3.0, 1.0]))
    portals = [SimpleNamespace(regions=(1, 2)), SimpleNamespace(regions=(2, 3))]
    d = exchange.read_ply(exchange.write_ply(tmp_path / "n.ply", SimpleNamespace(portal_ngons=ng, portals=portals)))
    assert [f.tolist() for f in d["faces"]] == [[0, 1, 2, 3, 4, 5], [6, 7, 8, 9]]
    assert np.allclose(d["vertices"], hexagon + quad)
    assert d["portal_id"].tolist() == [1, 0] and d["region_a"].tolist() == [2, 1]
    assert np.allclose(d["area"], [3.0, 1.0])
