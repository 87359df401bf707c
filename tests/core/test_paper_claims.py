"""The paper's own algorithm, held to the paper's claims (Section 3.3, Algorithms 1-2).

``paper_scan`` is Algorithms 1 and 2 translated line for line. On seeded random small
grids (nothing outside the grid is scene, as in the paper's code) we check:

1. its opening map equals Ω∞ from the definition (tests/core/oracles.py);
2. its forest is an opening forest (Definition 7);
3. the claim that its line scans give 6-connected trees. They do not always: 12 of the
   600 census grids below (2 %) have a tree that is not 6-connected, and
   ``COUNTER_EXAMPLE`` is a 5 x 5 one found by search and shrunk until no plane can be
   cropped and no empty voxel filled without the tree becoming connected.

The core's own forest (the nearest-centre rule) has disconnected trees less often (4 of
the 600 grids; an earlier largest-index rule gave 426); ``core.analyze`` repairs the
labels, and the last test checks they are 6-connected on the same grids. Run this file
as a script to print the counts.
"""

from __future__ import annotations

import cc3d
import numpy as np
import oracles
import pytest
from paper_scan import dilate_line, paper_opening_forest

import core

# The tree of the root at (0, 3, 2) (flat 17, D = 2) is {(0, 2, 1), (0, 3, 2), (0, 3, 3)}:
# (0, 2, 1) touches (0, 3, 2) only diagonally. Its ball (rows 2-4, columns 1-3) reached it
# through (0, 2, 2) during the scan along the last axis, but (0, 2, 2) itself was then
# taken by the larger ball of (0, 0, 4) (D = 3), and (0, 3, 1) went, by the tie rule, to
# the equal ball of (0, 4, 1).
COUNTER_EXAMPLE = np.array([[
    [1, 1, 0, 0, 0],
    [1, 1, 0, 0, 0],
    [1, 0, 0, 0, 0],
    [0, 0, 0, 0, 1],
    [0, 0, 0, 0, 1],
]], dtype=bool)


# ---- seeded small grids -------------------------------------------------------------------

def _slab(shape, axis, pos):
    sl = [slice(None)] * 3
    sl[axis] = pos
    return tuple(sl)


def random_grid(rng, kind, max_side=8, min_side=2):
    """One small grid of the named kind; always holds at least one scene and one empty voxel."""
    shape = [int(v) for v in rng.integers(min_side, max_side + 1, 3)]
    if kind == "thin":
        shape[int(rng.integers(3))] = int(rng.integers(1, 3))
    shape = tuple(shape)
    if kind in ("noise", "thin"):
        g = rng.random(shape) < rng.uniform(0.05, 0.4)
    elif kind in ("boxes", "clutter"):  # clutter: boxes on sparse noise
        g = rng.random(shape) < (rng.uniform(0.02, 0.3) if kind == "clutter" else 0.0)
        for _ in range(int(rng.integers(1, 6))):
            lo = [int(rng.integers(0, n)) for n in shape]
            hi = [a + int(rng.integers(1, 6)) for a in lo]
            g[tuple(slice(a, b) for a, b in zip(lo, hi))] = True
    elif kind == "rooms":  # a closed box split by a wall with a door
        g = np.zeros(shape, bool)
        for ax in range(3):
            g[_slab(shape, ax, 0)] = True
            g[_slab(shape, ax, -1)] = True
        ax = int(np.argmax(shape))
        wall = shape[ax] // 2
        g[_slab(shape, ax, wall)] = True
        door = [int(rng.integers(1, max(2, n - 1))) for n in shape]
        door[ax] = wall
        g[tuple(door)] = False
        g |= rng.random(shape) < 0.05
    elif kind == "planes":  # planes with holes
        g = np.zeros(shape, bool)
        for _ in range(int(rng.integers(1, 3))):
            ax = int(rng.integers(3))
            pos = int(rng.integers(shape[ax]))
            g[_slab(shape, ax, pos)] = True
            w = int(rng.integers(1, 3))
            hole = [slice(int(a), int(a) + w) for a in (rng.integers(0, n) for n in shape)]
            hole[ax] = pos
            g[tuple(hole)] = False
    else:
        raise ValueError(kind)
    if not g.any():
        g.flat[int(rng.integers(g.size))] = True
    if g.all():
        g.flat[int(rng.integers(g.size))] = False
    return g


KINDS = ("noise", "boxes", "clutter", "rooms", "planes", "thin")


def grids(count, seed, max_side=8, min_side=2):
    rng = np.random.default_rng(seed)
    return [random_grid(rng, KINDS[i % len(KINDS)], max_side, min_side) for i in range(count)]


ORACLE_GRIDS = grids(60, seed=2015, max_side=7)
CENSUS_GRIDS = grids(600, seed=4, max_side=14, min_side=4)


# ---- helpers ------------------------------------------------------------------------------

def tree_roots(forest):
    """Root (flat index) of every voxel: the end of its parent chain."""
    r = forest.reshape(-1).copy()
    while True:
        nxt = r[r]
        if np.array_equal(nxt, r):
            return r.reshape(forest.shape)
        r = nxt


def disconnected_trees(forest, solid, *, total=False):
    """Number of trees (in E) whose voxels are not one 6-connected set (and, if ``total``, of all trees)."""
    roots = np.where(solid, 0, tree_roots(forest) + 1)
    parts = cc3d.connected_components(roots.astype(np.uint32), connectivity=6)
    comps = np.unique(np.stack([parts[~solid], roots[~solid]]), axis=1)
    per_root = np.bincount(np.unique(comps[1], return_inverse=True)[1])
    bad = int((per_root > 1).sum())
    return (bad, int(per_root.size)) if total else bad


def definition7_violations(forest, opening, distance, solid):
    """Voxels of E where ``forest`` breaks Definition 7 (given the correct Ω and D).

    Roots must be exactly the voxels with Ω = D; a non-root's parent p must be the centre
    of a maximal ball of radius Ω(x) that contains x: D(p) = Ω(x) and d∞(x, p) < D(p).
    """
    own = np.arange(forest.size).reshape(forest.shape)
    p = forest
    pc = np.stack(np.unravel_index(p, forest.shape))
    xc = np.stack(np.unravel_index(own, forest.shape))
    cheb = np.abs(pc - xc).max(axis=0)
    dp = distance.reshape(-1)[p]
    root = opening == distance
    ok = np.where(root, p == own, (p != own) & (dp == opening) & (cheb < dp))
    return int((~ok & ~solid).sum())


# ---- 1 and 2: the literal algorithm against the definitions ------------------------------

@pytest.mark.parametrize("i", range(len(ORACLE_GRIDS)))
def test_paper_opening_is_definition_4_and_forest_is_definition_7(i):
    solid = ORACLE_GRIDS[i]
    dist = oracles.distance(solid)
    om, centres = oracles.opening(dist)
    opening, forest = paper_opening_forest(dist)
    assert np.array_equal(opening, om)
    f = forest.reshape(-1)
    own = np.arange(f.size)
    root = (om == dist).reshape(-1)
    empty = ~solid.reshape(-1)
    assert (f[root & empty] == own[root & empty]).all()
    nonroot = np.flatnonzero(~root & empty)
    assert centres[nonroot, f[nonroot]].all()


def test_paper_scan_matches_core_opening_on_larger_grids():
    for solid in CENSUS_GRIDS[:120]:
        dist = core.chessboard_distance(solid)
        opening, forest = paper_opening_forest(dist)
        assert np.array_equal(opening, core.opening_forest(dist).opening)
        assert definition7_violations(forest, opening, dist.astype(np.int64), solid) == 0


def test_dilate_line_on_the_papers_terms():
    r = [1, 3, 1, 0, 2, 1, 1]
    c = list(range(7))
    dilate_line(r, c)  # forward only: a ball reaches i + radius - 1
    assert r == [1, 3, 3, 0, 2, 2, 1] and c == [0, 1, 1, 3, 4, 4, 6]


# ---- 3: 6-connected trees? ----------------------------------------------------------------

def test_counter_example_tree_is_not_6_connected():
    """Shows the claim failing; this test would fail if the paper's trees were always 6-connected."""
    solid = COUNTER_EXAMPLE
    dist = oracles.distance(solid)
    opening, forest = paper_opening_forest(dist)
    assert np.array_equal(opening, oracles.opening(dist)[0])
    assert definition7_violations(forest, opening, dist, solid) == 0  # a valid opening forest...
    roots = tree_roots(forest)
    tree = np.argwhere((roots == 17) & ~solid).tolist()
    assert tree == [[0, 2, 1], [0, 3, 2], [0, 3, 3]]
    assert disconnected_trees(forest, solid) == 1  # ...whose tree of root 17 is in two pieces
    # and the product's labels are 6-connected all the same
    labels = core.analyze(solid, merge=0).labels
    assert _labels_connected(labels)


def census(grids_=None):
    """Counts over CENSUS_GRIDS of grids (and trees) with a tree that is not 6-connected.

    ``paper_forest`` / ``core_forest``: grids where the paper's scans / the core's
    nearest-centre rule give at least one disconnected tree; ``*_trees``: (disconnected
    trees, all trees) summed over the grids.
    """
    grids_ = CENSUS_GRIDS if grids_ is None else grids_
    out = {"grids": len(grids_), "paper_forest": 0, "core_forest": 0,
           "paper_trees": [0, 0], "core_trees": [0, 0]}
    for solid in grids_:
        dist = core.chessboard_distance(solid)
        for name, forest in (("paper", paper_opening_forest(dist)[1]),
                             ("core", core.opening_forest(dist).forest)):
            bad, trees = disconnected_trees(forest, solid, total=True)
            out[f"{name}_forest"] += bad > 0
            out[f"{name}_trees"][0] += bad
            out[f"{name}_trees"][1] += trees
    return out


def test_tree_census_on_random_grids():
    counts = census()
    print(counts)
    # Fixed seeds, so fixed counts: the paper's scans break the claim on some grids,
    # the core's nearest-centre rule on fewer, but not on none.
    assert 0 < counts["core_forest"] < counts["paper_forest"]


def _labels_connected(labels):
    parts = cc3d.connected_components(labels, connectivity=6)
    return int(parts.max()) == len(np.unique(labels[labels > 0]))


def test_analyze_labels_are_6_connected_on_the_census_grids():
    for solid in CENSUS_GRIDS:
        assert _labels_connected(core.analyze(solid, merge=0).labels)


if __name__ == "__main__":
    print(census())
