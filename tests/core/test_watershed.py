"""The watershed labeling (the paper's future work): properties on random grids."""

import grids
import numpy as np
import oracles

import core


def test_watershed_labels_every_empty_voxel_in_connected_regions_that_keep_their_seeds():
    for kind, solid in grids.cases(400, seed=130):
        if not solid.any():
            continue
        res = core.analyze(solid, merge=0)
        lab = core.watershed_labels(res.opening, res.region_roots, solid)
        assert lab.dtype == np.int32 and (lab[solid] == 0).all() and (lab[~solid] > 0).all(), kind
        seeds = res.region_roots > 0
        np.testing.assert_array_equal(lab[seeds], res.region_roots[seeds])
        for r in range(1, int(lab.max()) + 1):
            assert oracles.is_6_connected(lab == r), (kind, r)


def test_watershed_floods_from_the_larger_opening_first():
    # Along a line: a wide basin (Ω 3) and a narrow one (Ω 1) seeded at their ends. The voxels
    # of opening 2 go to the wide basin before the narrow one floods; then both spread one
    # voxel a step through opening 1 and meet half-way (a tie goes to the smaller label).
    om = np.array([[[3, 3, 3, 2, 2, 1, 1, 1, 1]]], np.uint8)
    rr = np.array([[[1, 0, 0, 0, 0, 0, 0, 0, 2]]], np.int32)
    assert core.watershed_labels(om, rr, om == 0).tolist() == [[[1, 1, 1, 1, 1, 1, 1, 2, 2]]]


def test_watershed_is_selectable_in_analyze():
    rng = np.random.default_rng(3)
    s = rng.random((14, 12, 10)) < 0.2
    res = core.analyze(s, merge=0, labeling="watershed")
    np.testing.assert_array_equal(res.labels, core.watershed_labels(res.opening, res.region_roots, s))
    assert res.labeling == "watershed" and len(res.regions) == int(res.region_roots.max())
    merged = core.analyze(s, labeling="watershed")
    assert merged.stats["regions"] <= res.stats["regions"]
