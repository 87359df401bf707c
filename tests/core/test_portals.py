import grids
import numpy as np
import oracles
import pytest

import core


@pytest.mark.parametrize("border", ["empty", "solid"])
def test_portals_match_definition_on_random_grids(border):
    for kind, solid in grids.cases(800, seed=41 if border == "empty" else 42):
        if border == "empty" and not solid.any():
            continue
        res = core.analyze(solid, border=border, merge=0)
        want = oracles.portal_faces(res.labels)
        got = {p.regions: p for p in res.portals}
        assert set(got) == set(want), kind
        assert [p.regions for p in res.portals] == sorted(got)
        for pair, p in got.items():
            assert pair[0] < pair[1]
            assert p.faces.shape[1] == 4 and p.faces.dtype.kind == "i"
            assert {tuple(map(int, f)) for f in p.faces} == want[pair]
            assert p.area == len(want[pair]) == p.face_count
        # The region graph agrees with the portals and the labels.
        assert len(res.regions) == res.labels.max()
        # analyze's graph, from the known root openings, is the one found from the grid
        assert res.regions == core.region_graph(res.labels, res.portals, res.region_roots, res.opening)
        for r in res.regions:
            assert r.voxel_count == int((res.labels == r.label).sum())
            assert r.root_opening == res.opening[res.region_roots == r.label].max()
            for nb, area in r.neighbours.items():
                assert got[(min(r.label, nb), max(r.label, nb))].area == area


def test_portal_faces_lie_between_two_empty_voxels_of_the_named_regions():
    rng = np.random.default_rng(2)
    s = rng.random((16, 14, 12)) < 0.2
    res = core.analyze(s, border="solid", merge=0)
    for p in res.portals:
        i, j, k, ax = p.faces.T
        step = np.eye(3, dtype=int)[ax]
        a = res.labels[i, j, k]
        b = res.labels[i + step[:, 0], j + step[:, 1], k + step[:, 2]]
        assert set(map(tuple, np.sort(np.stack([a, b], 1), axis=1))) == {p.regions}


def test_portal_world_centroid_normal_and_region_world_volume():
    """Two rooms along x joined by one door: the portal sits on the door, faces +x from the
    lower label to the higher, and its centroid is in world units of the grid's frame."""
    s = np.ones((11, 5, 5), bool)
    s[1:5, 1:4, 1:4] = False
    s[6:10, 1:4, 1:4] = False
    s[5, 2, 2] = False  # the door
    grid = core.VoxelGrid(s, np.array([10.0, -2.0, 1.0]), 0.5)
    res = core.analyze(grid, merge=0)
    # brute force: every face between two empty voxels of different regions, per pair
    for p in res.portals:
        a, b = p.regions
        centres, normal = [], np.zeros(3)
        for i, j, k, axis in p.faces.tolist():
            lo = res.labels[i, j, k]
            centres.append(np.array([i, j, k], float) + 0.5 + 0.5 * np.eye(3)[axis])
            normal += np.eye(3)[axis] * (1 if lo == a else -1)
        np.testing.assert_allclose(p.centroid, grid.origin + 0.5 * np.mean(centres, axis=0))
        if np.linalg.norm(normal):
            np.testing.assert_allclose(p.normal, normal / np.linalg.norm(normal))
    for r in res.regions:
        assert r.world_volume == pytest.approx(r.voxel_count * 0.125)
    door = [p for p in res.portals if np.isclose(p.centroid[0], 10.0 + 0.5 * 5.5)
            or np.isclose(p.centroid[0], 10.0 + 0.5 * 5.0) or np.isclose(p.centroid[0], 10.0 + 0.5 * 6.0)]
    assert door and all(abs(p.normal[0]) == 1 for p in door)


def _same_portals(got, want):
    assert [p.regions for p in got] == [p.regions for p in want]
    for g, w in zip(got, want):
        assert g.faces.dtype == w.faces.dtype and np.array_equal(g.faces, w.faces)
        assert (g.area, g.passage_radius) == (w.area, w.passage_radius)
        assert np.array_equal(g.centroid, w.centroid) and np.array_equal(g.normal, w.normal)


def test_merged_portals_and_graph_equal_those_of_the_merged_labels():
    """The portals and region graph of mapping[labels] found from the leaves' are those a scan
    of the merged grid finds, face for face and bit for bit, for random maps of the labels."""
    from core.analysis.portals import merged_portals, merged_regions

    rng = np.random.default_rng(7)
    checked = 0
    for kind, solid in grids.cases(300, seed=43):
        res = core.analyze(solid, border="solid", merge=0)
        n = int(res.labels.max())
        frame = (res.opening, np.array([1.5, -2.0, 0.25]), 0.3)
        leaf = core.extract_portals(res.labels, *frame)
        for groups in (1, max(1, n // 2), n):
            mapping = np.concatenate([[0], rng.integers(1, groups + 1, n)]).astype(np.int32)
            got = merged_portals(leaf, mapping, res.labels, *frame)
            want = core.extract_portals(mapping[res.labels], *frame)
            _same_portals(got, want)
            leaf_graph = core.region_graph(res.labels, leaf, res.region_roots, res.opening, 0.3)
            assert merged_regions(leaf_graph, mapping, got, 0.3) == core.region_graph(
                mapping[res.labels], want, res.region_roots, res.opening, 0.3)
            checked += bool(leaf)
    assert checked > 100


def test_portals_scanned_by_thin_slabs_are_the_same(monkeypatch):
    from core.analysis import portals

    rng = np.random.default_rng(8)
    for _ in range(20):
        lab = rng.integers(0, 5, tuple(rng.integers(1, 9, 3))).astype(np.int32)
        om = rng.integers(0, 4, lab.shape).astype(np.uint8)
        whole = core.extract_portals(lab, om)
        monkeypatch.setattr(portals, "_SLAB", 1)  # one plane of axis 0 at a time
        _same_portals(core.extract_portals(lab, om), whole)
        monkeypatch.setattr(portals, "_SLAB", 1 << 20)


def test_lookup_is_fancy_indexing():
    from core._runtime import chunked

    rng = np.random.default_rng(9)
    for shape in ((1, 1, 1), (3, 4, 5), (70, 80, 90)):
        keys = rng.integers(0, 40, shape).astype(np.int32)
        table = rng.integers(0, 9, 40).astype(np.int32)
        got = chunked.lookup(table, keys)
        assert got.dtype == table.dtype and np.array_equal(got, table[keys])
        assert np.array_equal(chunked.bincount(keys, 40), np.bincount(keys.ravel(), minlength=40))
        runs = np.repeat(keys.ravel()[: keys.size // 9], 9).reshape(-1)  # runs of 9: counted by runs
        assert np.array_equal(chunked.bincount(runs, 40), np.bincount(runs, minlength=40))
