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
        for r in res.regions:
            assert r.voxel_count == int((res.labels == r.label).sum())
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
