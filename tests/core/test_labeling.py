import grids
import numpy as np
import oracles
import pytest

import core


def _analyze(solid, border):
    return core.analyze(solid, border=border, merge=0)


@pytest.mark.parametrize("border", ["empty", "solid"])
def test_labelings_match_definitions_on_random_grids(border):
    detached_seen = 0
    n = 0
    for kind, solid in grids.cases(1200, seed=31 if border == "empty" else 32):
        if border == "empty" and not solid.any():
            continue
        res = _analyze(solid, border)
        empty = ~solid
        # Definitions 5-6: LΩ partitions E into maximal 6-connected sets of equal opening.
        np.testing.assert_array_equal(res.opening_labels, oracles.components(empty, res.opening))
        # Definition 8: region roots are 6-connected sets of forest roots of equal opening.
        own = np.arange(solid.size).reshape(solid.shape)
        roots = (res.forest == own) & empty
        np.testing.assert_array_equal(res.region_roots, oracles.components(roots, res.opening))
        # Definition 9, then the connectivity rule.
        lf = oracles.forest_labels(res.forest, res.region_roots, solid)
        lab = res.labels
        assert lab.dtype == np.int32 and (lab[solid] == 0).all() and (lab[empty] > 0).all()
        changed = lab != lf
        assert changed.sum() == res.stats["reassigned_voxels"]
        m = int(res.region_roots.max())
        assert lab.max() == m
        for r in range(1, m + 1):
            region = lab == r
            assert oracles.is_6_connected(region), (kind, r)
            assert region[res.region_roots == r].all()  # a region keeps its root
        if res.stats["detached_parts"]:
            detached_seen += 1
            # Relabelled voxels came from parts of Definition-9 regions cut off from their root.
            comp = oracles.components(empty, lf)
            for c in np.unique(comp[changed]):
                part = comp == c
                assert not (res.region_roots[part] > 0).any()
        n += 1
    assert n > 1000


def _max_index_forest(solid):
    """Another valid opening forest (Definition 7): the centre of largest flat index."""
    d = oracles.distance(solid)
    om, centres = oracles.opening(d)
    f = np.arange(solid.size)
    nonroot = np.flatnonzero(om.reshape(-1) != d.reshape(-1))
    for x in nonroot:
        f[x] = np.flatnonzero(centres[x]).max()
    return d, om, f.reshape(solid.shape).astype(np.int64)


def test_definition_9_regions_can_be_disconnected_and_the_rule_reconnects_them():
    """The paper says opening-forest regions are connected. Not for every valid forest: with
    the largest-index centre as parent, one scene voxel in an otherwise empty grid (border
    'empty') gives a Definition-9 region in two 6-connected parts (found by searching random
    grids). The product's nearest-centre forest does not split here, and the rule repairs
    any forest that does."""
    s = np.zeros((4, 3, 7), bool)
    s[0, 2, 2] = True
    d, om, forest = _max_index_forest(s)
    roots = core.forest_roots(om, d)
    rr = core.region_roots(om, roots)
    fl = core.forest_labeling(forest, rr, s, om)
    np.testing.assert_array_equal(fl.definition_labels, oracles.forest_labels(forest, rr, s))
    split = [r for r in range(1, rr.max() + 1) if not oracles.is_6_connected(fl.definition_labels == r)]
    assert split, "Definition 9 gave connected regions here"
    assert fl.detached_parts >= 1 and fl.reassigned_voxels == int((fl.labels != fl.definition_labels).sum()) > 0
    for r in range(1, rr.max() + 1):
        assert oracles.is_6_connected(fl.labels == r)
    # The product's own forest keeps every region of this grid connected.
    assert core.analyze(s, merge=0).stats["reassigned_voxels"] == 0


def test_opening_labeling_makes_false_positive_regions_that_the_forest_does_not():
    """Paper Fig. 3: a shallow niche off a room is its own opening region (LΩ) but, being
    covered by the room's maximal balls, belongs to the room's forest region (Lf)."""
    s = np.ones((13, 13, 9), bool)
    s[1:12, 1:12, 1:8] = False  # a room 11 x 11 x 7
    s[5:8, 12, 3:6] = False  # a niche 3 wide and 1 deep in the wall at y = 12, lit by nothing
    res = core.analyze(s, border="solid", merge=0)
    niche = np.zeros_like(s)
    niche[5:8, 12, 3:6] = True
    room_label_om = np.bincount(res.opening_labels[1:12, 1:12, 1:8].ravel()).argmax()
    assert set(np.unique(res.opening_labels[niche])) != {room_label_om}  # LΩ: a separate region A
    room_label = np.bincount(res.labels[1:12, 1:12, 1:8].ravel()).argmax()
    assert set(np.unique(res.labels[niche])) == {room_label}  # Lf: part of the room (region B)
    assert res.opening_labels.max() > res.stats["regions"]


def test_two_rooms_joined_by_a_door_are_separated_by_portals_at_the_door():
    s = np.zeros((21, 11, 11), bool)
    s[10] = True
    s[10, 4:7, 4:7] = False  # a 3 x 3 door in the wall x = 10
    res = core.analyze(s, border="solid", merge=0)
    left = set(np.unique(res.labels[:9]))
    right = set(np.unique(res.labels[12:]))
    assert len(left) == 1 and len(right) == 1 and left != right
    assert res.opening[10, 5, 5] < res.opening[5, 5, 5]
    assert res.portals
    for p in res.portals:  # every portal face is in the doorway: between x = 9 and x = 11, inside its frame
        i, j, k, ax = p.faces.T
        assert ((i >= 9) & (i <= 10)).all() and ((j >= 3) & (j <= 6)).all() and ((k >= 3) & (k <= 6)).all()


def test_the_products_own_forest_can_detach_a_part_and_the_rule_reattaches_it():
    """The nearest-centre forest splits Definition-9 regions far less often than other
    valid forests, but not never: this seeded grid (8 x 10 x 10) has one detached part."""
    kind, s = list(grids.cases(400, seed=201, max_side=12))[121]
    assert s.shape == (8, 10, 10)
    res = core.analyze(s, border="empty", merge=0)
    assert res.stats["detached_parts"] == 1 and res.stats["reassigned_voxels"] == 2
    for r in range(1, res.labels.max() + 1):
        assert oracles.is_6_connected(res.labels == r)


def test_a_forest_whose_chains_never_reach_a_root_is_refused():
    s = np.zeros((1, 1, 6), bool)
    s[0, 0, 0] = True
    d = core.chessboard_distance(s)
    om = core.opening_forest(d).opening
    rr = core.region_roots(om, core.forest_roots(om, d))
    bad = np.arange(6, dtype=np.int64).reshape(1, 1, 6)
    nonroot = np.flatnonzero((rr.reshape(-1) == 0) & ~s.reshape(-1))
    assert nonroot.tolist() == [1, 2, 3, 4]  # D = 0..5, the ball of voxel 5 covers 1..5
    bad.reshape(-1)[nonroot] = np.roll(nonroot, 1)  # a cycle among the non-roots
    with pytest.raises(ValueError, match="not an opening forest"):
        core.forest_labeling(bad, rr, s, om)


def test_root_voxels_name_one_voxel_of_each_label():
    rng = np.random.default_rng(5)
    for _ in range(30):
        rr = rng.integers(0, 6, tuple(rng.integers(1, 7, 3))).astype(np.int32) * (rng.random() < 0.9)
        got = core.analysis.labeling.root_voxels(rr)
        flat = rr.reshape(-1)
        assert got.dtype == np.int64 and len(got) == flat.max() + 1 and got[0] == -1
        for label in range(1, len(got)):
            held = label in flat
            assert (got[label] >= 0) == held and (not held or flat[got[label]] == label)


def test_chunked_labels_repaired_in_place_are_the_same(monkeypatch):
    """The chunks of Lf's chain following and lookups, the in-place repair and the region
    roots made without masks change no label: chunks of a few voxels against one chunk,
    on random grids and on the grid whose product forest detaches a part."""
    from core.analysis import labeling

    cases = list(grids.cases(400, seed=201, max_side=12))
    detached = 0
    for kind, s in cases[115:130]:
        if not s.any():
            continue
        d = core.chessboard_distance(s)
        of = core.opening_forest(d)
        rr = core.region_roots(of.opening, core.forest_roots(of.opening, d))
        whole = core.forest_labeling(of.forest, rr, s, of.opening)
        monkeypatch.setattr(labeling, "_CHUNK", 7)
        monkeypatch.setattr(labeling, "_TAKE", 5)
        got, at = labeling.forest_region_roots(of.opening, d)
        np.testing.assert_array_equal(got, rr)
        np.testing.assert_array_equal(rr.reshape(-1)[at[1:]], np.arange(1, len(at)))
        assert at[0] == -1 and len(at) == rr.max() + 1
        np.testing.assert_array_equal(whole.definition_labels, oracles.forest_labels(of.forest, rr, s))
        small = core.forest_labeling(of.forest, rr, s, of.opening, keep_definition=False)
        assert small.definition_labels is None
        np.testing.assert_array_equal(small.labels, whole.labels)
        assert (small.reassigned_voxels, small.detached_parts) == (whole.reassigned_voxels, whole.detached_parts)
        detached += small.detached_parts
        monkeypatch.undo()
    assert detached >= 1  # the grid 121 (see above) is among them
