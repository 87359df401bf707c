"""The region hierarchy: passage radius against a brute-force oracle, the merge rule on
hand-made grids, merge=0 is the paper, merged regions are connected, stability on a sample."""

import doctest
import itertools
import math

import grids
import numpy as np
import oracles
import pytest
from test_samples import _closed

import core
import core.analysis.hierarchy
import core.analysis.watershed
import core.scenes.house
from core.scenes import samples


def _passage_oracle(labels, opening, pair):
    """max over 6-adjacent voxel pairs (x, y) of the two regions of min(Ω(x), Ω(y)), by loops."""
    best = 0
    for x in oracles.coords(labels.shape):
        for step in oracles.FACE_AXES:
            y = x + step
            if (y >= labels.shape).any():
                continue
            if {int(labels[tuple(x)]), int(labels[tuple(y)])} == set(pair):
                best = max(best, int(min(opening[tuple(x)], opening[tuple(y)])))
    return best


@pytest.mark.parametrize("module", [core.analysis.hierarchy, core.analysis.watershed, core.scenes.house])
def test_docstring_examples_run(module):
    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0


def test_passage_radius_matches_the_oracle_on_random_grids():
    checked = 0
    for kind, solid in grids.cases(150, seed=120, max_side=6):
        if not solid.any():
            continue
        res = core.analyze(solid, merge=0)
        for p in res.portals:
            want = _passage_oracle(res.labels, res.opening, p.regions)
            assert core.passage_radius(res.labels, res.opening, p) == want == p.passage_radius, kind
            checked += 1
    assert checked > 100


def _room(shape):
    """A box of empty voxels inside one layer of scene voxels."""
    s = np.ones(shape, bool)
    s[1:-1, 1:-1, 1:-1] = False
    return s


def _tree(solid, labels):
    """The hierarchy over a hand-made labeling, with the real opening and region roots."""
    res = core.analyze(solid, merge=0)
    labels = np.where(solid, 0, labels).astype(np.int32)
    portals = core.extract_portals(labels, res.opening)
    regions = core.region_graph(labels, portals, res.region_roots, res.opening)
    return core.region_hierarchy(labels, res.opening, res.region_roots, portals, regions)


def test_a_room_cut_in_two_merges():
    s = _room((24, 11, 11))
    lab = np.ones(s.shape, np.int32)
    lab[12:] = 2
    tree = _tree(s, lab)
    assert tree.level.tolist() == [0.0]  # the cut is as wide as the room
    assert core.cut_hierarchy(tree, core.DEFAULT_MERGE).tolist() == [0, 1, 1]
    assert core.cut_hierarchy(tree, 0).tolist() == [0, 1, 2]


def test_a_door_stays_and_its_sliver_joins_a_room():
    s = _room((25, 13, 13))
    s[12] = True
    s[12, 6:8, 5:8] = False  # a door 2 x 3 voxels in a wall between two rooms 11 voxels wide
    res = core.analyze(s)
    a, b = res.labels[5, 6, 6], res.labels[19, 6, 6]
    assert a != b and res.stats["regions"] == 2
    assert [p.passage_radius for p in res.portals] == [1]
    assert res.labels[12, 6, 6] in (a, b)  # the doorway's own region joined a room
    assert core.analyze(s, merge=0).stats["regions"] == 3


def test_a_nook_under_a_table_stays():
    s = _room((30, 30, 16))
    s[8:20, 8:20, 4] = True  # a table top 3 voxels above the floor
    for x, y in ((8, 8), (8, 19), (19, 8), (19, 19)):
        s[x, y, 1:4] = True
    res = core.analyze(s)
    under, room, above = res.labels[14, 14, 2], res.labels[3, 3, 8], res.labels[14, 14, 10]
    assert under != room and above == room


def test_a_sliver_joins_the_neighbour_it_shares_most_faces_with():
    s = _room((24, 24, 14))
    s[12] = True
    s[12, 10:12, 5:7] = False  # two rooms and a door
    lab = np.ones(s.shape, np.int32)
    lab[1, 5:8, 1] = 2  # three voxels along a wall of the first room
    lab[12:] = 3
    tree = _tree(s, lab)
    assert len(tree.level) == 2 and tree.level[0] == 0.0
    assert {int(tree.left[0]), int(tree.right[0])} == {1, 2}
    assert core.cut_hierarchy(tree, 1e-9).tolist() == [0, 1, 1, 2]


def test_a_gap_opening_equally_onto_two_spaces_joins_the_larger():
    """A gap between two columns, as wide towards a tall nave as towards a low aisle: it joins
    the nave (the larger root opening), so the aisle's region holds none of the nave's voxels."""
    s = np.ones((20, 27, 18), bool)
    s[1:19, 1:16, 1:17] = False          # the nave, 16 voxels high
    s[1:19, 19:26, 1:8] = False          # the aisle, 7 voxels high
    s[8:11, 16:19, 1:6] = False          # the gap through a wall 3 voxels thick
    lab = np.ones(s.shape, np.int32)
    lab[:, 16:19] = 2
    lab[:, 19:] = 3
    tree = _tree(s, lab)
    cut = core.cut_hierarchy(tree, core.DEFAULT_MERGE)
    assert cut[2] == cut[1] != cut[3]
    assert core.cut_hierarchy(tree, 0).tolist() == [0, 1, 2, 3]


def test_the_spaces_on_the_grid_border_are_one_outside():
    """border="empty": the air above and below a floor spanning the grid, joined inside it by a
    small hole only, is one space beyond the grid (level 0); with border="solid" the hole is a
    door between two rooms."""
    s = np.zeros((16, 16, 20), bool)
    s[:, :, 9:11] = True
    s[7:9, 7:9, 9:11] = False            # a hole 2 x 2 voxels through the floor
    assert core.analyze(s).stats["regions"] == 1
    assert core.analyze(s, merge=0).stats["regions"] >= 2
    assert core.analyze(s, border="solid").stats["regions"] == 2


def test_merge_zero_is_the_paper_and_levels_nest():
    for kind, solid in grids.cases(300, seed=121):
        if not solid.any():
            continue
        res = core.analyze(solid, merge=0)
        lf = core.forest_labeling(res.forest, res.region_roots, solid, res.opening).labels
        np.testing.assert_array_equal(res.labels, lf)
        tree = res.hierarchy
        assert np.all(np.diff(tree.level) >= 0)
        assert (core.cut_hierarchy(tree, 0) == np.arange(tree.leaves + 1)).all()
        prev = None
        for t in (0, 0.2, core.DEFAULT_MERGE, 0.8, 1):
            m = core.cut_hierarchy(tree, t)
            if prev is not None:  # a coarser level only joins regions of the finer one
                pairs = set(zip(prev[1:].tolist(), m[1:].tolist()))
                assert len({a for a, _ in pairs}) == len(pairs), kind
            prev = m


def _with_the_world(solid, lab):
    """The grid inside one more layer of empty voxels (border="empty": nothing outside the grid
    is scene), that layer carrying a label of its own: a pocket on the border that the hierarchy
    joined to another border region is connected to it through that layer."""
    border = np.setdiff1d(np.unique(np.concatenate([np.take(lab, i, a).ravel() for a in range(3)
                                                    for i in (0, -1)])), [0])
    if not len(border):
        return solid, lab
    world = int(lab.max()) + 1
    wl = np.pad(lab, 1, constant_values=world)
    for r in border:  # a border region and the world around the grid are one 6-connected space
        wl[wl == r] = world
    return np.pad(solid, 1, constant_values=False), wl


def test_merged_regions_are_6_connected_and_merge_one_joins_each_space():
    """Each merged region is 6-connected (the outside through the empty world beyond the grid),
    and merge=1 leaves one region per connected space."""
    for kind, solid in grids.cases(300, seed=122):
        if not solid.any():
            continue
        for t in (core.DEFAULT_MERGE, 1.0):
            res = core.analyze(solid, merge=t)
            lab = res.labels
            assert (lab[~solid] > 0).all() and (lab[solid] == 0).all()
            world_solid, world_lab = _with_the_world(solid, lab)
            for r in np.unique(world_lab[world_lab > 0]):
                assert oracles.is_6_connected(world_lab == r), (kind, t, r)
        spaces = oracles.components(~solid, np.zeros(solid.shape, np.int8))
        # merge=1: one region per connected space, except that the spaces on the grid's border
        # are one, the world around the scene, joined beyond the grid
        on_border = np.setdiff1d(np.unique(np.concatenate([np.take(spaces, i, a).ravel()
                                                           for a in range(3) for i in (0, -1)])), [0])
        assert int(lab.max()) == int(spaces.max()) - max(len(on_border) - 1, 0), kind


def test_merge_regions_equals_analyze_at_that_level():
    rng = np.random.default_rng(5)
    s = rng.random((18, 16, 12)) < 0.15
    base = core.analyze(s, merge=0)
    for t in (0, 0.3, core.DEFAULT_MERGE, 0.9):
        a, b = core.merge_regions(base, t), core.analyze(s, merge=t)
        np.testing.assert_array_equal(a.labels, b.labels)
        assert [p.regions for p in a.portals] == [p.regions for p in b.portals]
        assert [(g.voxel_count, g.root_opening) for g in a.regions] == \
               [(g.voxel_count, g.root_opening) for g in b.regions]
        assert a.merge == b.merge == t
    with pytest.raises(ValueError, match="merge"):
        core.analyze(s, merge=1.5)


def _count(scene, n, shift, angle):
    lo, hi = scene.bounds
    vs = float((hi - lo).max() / n)
    c0 = (lo + hi) / 2
    a = math.radians(angle)
    rot = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    v = (scene.vertices - c0) @ rot.T + c0 + np.asarray(shift) * vs
    grid = core.voxelize(v, scene.triangles, voxel_size=vs, bounds=[lo - 2 * vs, hi + 2 * vs], fill=True)
    seeds = [grid.to_voxel((np.asarray(p) - c0) @ rot.T + c0 + np.asarray(shift) * vs)
             for p in scene.points.values()]
    solid = core.keep_reachable(grid.solid, np.array(seeds, int))
    return core.analyze(solid).stats["regions"], core.analyze(solid, merge=0).stats["regions"]


@pytest.mark.parametrize("name", ["ajar_door", "church"])
def test_merged_region_count_is_stable_under_shifts_and_turns(name):
    scene = samples.sample_scene(name)
    counts = [_count(scene, 80, shift, angle)
              for shift, angle in (((0, 0, 0), 0), ((0.5, 0.5, 0.5), 0), ((0.3, 0.7, 0.2), 0), ((0, 0, 0), 1.0))]
    merged = [c[0] for c in counts]
    want = {"ajar_door": 3, "church": 4}[name]  # the named spaces: back room, main room, under the table
    assert all(abs(c - want) <= 1 for c in merged), counts
    assert max(merged) - min(merged) <= 1, counts


def test_the_house_has_its_named_spaces_and_passages():
    h = core.scenes.house.house()
    assert set(h.areas) == {"living", "kitchen", "hall", "bedroom_1", "bedroom_2", "landing"}
    assert {"door_bedroom_2", "arch", "stair_well"} <= set(h.passages)
    assert core.scenes.house.narrowest(h) == pytest.approx(0.9 * math.sin(math.radians(20)))
    again = core.scenes.house.house(**h.params)  # the parameters rebuild the scene
    np.testing.assert_array_equal(again.vertices, h.vertices)
    for p in h.parts:
        assert _closed(p.triangles), p.name
    v = h.vertices
    boxes = [(v[i:i + 8].min(0), v[i:i + 8].max(0)) for i in range(0, len(v), 8)]
    for a, b in itertools.combinations(boxes, 2):  # closed boxes that do not overlap
        assert not np.all(np.minimum(a[1], b[1]) - np.maximum(a[0], b[0]) > 1e-9)
    grid = core.voxelize(h.vertices, h.triangles, resolution=64, fill=True)
    for name, point in h.points.items():  # every named point is in empty space
        assert not grid.solid[tuple(grid.to_voxel(point))], name
    seeds = np.array([grid.to_voxel(h.points["living"])])
    reach = ~core.keep_reachable(grid.solid, seeds)
    for name, point in h.points.items():  # ... and every room is reachable from the living room
        assert reach[tuple(grid.to_voxel(point))], name
    assert not reach[0, 0, 0]  # but the outside is not: the windows are glazed


def _naive_joins(regions, portals, radii, pairs):
    """The tree's joins written plainly: every join builds the new node's edges afresh."""
    edges = {i: {} for i in range(1, len(regions) + 1)}
    for p, rad in zip(portals, radii):
        a, b = p.regions
        edges[a][b], edges[b][a] = [rad, p.face_count], [rad, p.face_count]
    c = len(regions)
    for a, b in pairs:
        c += 1
        merged = {}
        for src in (a, b):
            for nb, (rad, faces) in edges.pop(src).items():
                del edges[nb][src]
                if nb not in (a, b):
                    cur = merged.setdefault(nb, [0, 0])
                    cur[0], cur[1] = max(cur[0], rad), cur[1] + faces
        edges[c] = merged
        for nb, e in merged.items():
            edges[nb][c] = list(e)
    return edges


@pytest.mark.parametrize("seed", range(20))
def test_joins_keep_the_edges_of_joining_plainly(seed):
    """A join keeps the slot of the node with more neighbours (linear, not quadratic, when
    thousands of slivers join one room): the edges must be those of the plain rebuild."""
    rng = np.random.default_rng(seed)
    res = core.analyze(rng.random((12, 12, 12)) < 0.4, merge=0)
    radii = [int(p.face_count) % 5 for p in res.portals]
    tree = core.analysis.hierarchy._Tree(res.regions, res.portals, radii)
    pairs = []
    while len(tree.alive) > 1:
        alive = sorted(tree.alive)
        a = int(rng.choice(alive))
        nbs = tree.neighbours(a)
        b = int(rng.choice(sorted(nbs))) if nbs and rng.random() < 0.8 else int(rng.choice(alive))
        if a == b:
            continue
        tree.join(a, b, 0.0)
        pairs.append((a, b))
        plain = _naive_joins(res.regions, res.portals, radii, pairs)
        assert sorted(plain) == sorted(tree.alive)
        assert all(tree.neighbours(x) == plain[x] for x in tree.alive)
    assert len(pairs) == len(res.regions) - 1 >= 4
