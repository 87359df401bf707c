import numpy as np
import pytest

import core
import grids
import oracles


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
