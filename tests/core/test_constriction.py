"""The section ratio (core.analysis.constriction) on small hand-made grids."""

import numpy as np
import pytest

import core
from core.analysis.constriction import in_level_order, section_levels
from core.analysis.hierarchy import RegionHierarchy


def _rooms_joined_by_an_arch(arch_width, arch_height, room_height=6):
    """Two rooms 10 x 12 voxels, ``room_height`` high, through an arch in a one-voxel wall."""
    s = np.ones((23, 14, room_height + 2), bool)
    s[1:11, 1:13, 1:-1] = False
    s[12:22, 1:13, 1:-1] = False
    y0 = (14 - arch_width) // 2
    s[11, y0:y0 + arch_width, 1:1 + arch_height] = False
    return s


def _regions_of_the_rooms(res):
    return res.labels[5, 6, 4], res.labels[17, 6, 4]


def test_a_wide_arch_under_a_low_ceiling_is_a_boundary():
    """The arch is 5 of the rooms' 12 voxels wide and 5 of their 8 high: the widest ball through
    it is 3/4 of the rooms' (the ball ratio merges them), its area a quarter of their section."""
    s = _rooms_joined_by_an_arch(5, 5, 8)
    res = core.analyze(s, border="solid")
    a, b = _regions_of_the_rooms(res)
    assert a != b
    base = core.analyze(s, border="solid", merge=0)
    ball = core.region_hierarchy(base.paper_labels, base.opening, base.leaf_roots, base.leaf_portals,
                                 base.leaf_regions, section=False)
    mapping = core.cut_hierarchy(ball, core.DEFAULT_MERGE)
    assert mapping[base.paper_labels[5, 6, 4]] == mapping[base.paper_labels[17, 6, 4]]  # ball alone: one


def test_a_wall_open_over_most_of_its_section_still_merges():
    """Open across its width, three quarters of its height: the section ratio merges. The top
    of the opening is 2 voxels below the ceilings, a lintel (core.analysis.headroom) where that
    is 0.2 m or more: at 5 cm voxels (0.1 m) the rooms merge, at 10 cm (0.2 m) they do not."""
    s = _rooms_joined_by_an_arch(12, 6, 8)
    a, b = _regions_of_the_rooms(core.analyze(core.VoxelGrid(s, voxel_size=0.05), border="solid", merge=0))
    assert a != b  # the paper's regions split it
    a, b = _regions_of_the_rooms(core.analyze(core.VoxelGrid(s, voxel_size=0.05), border="solid"))
    assert a == b
    a, b = _regions_of_the_rooms(core.analyze(core.VoxelGrid(s, voxel_size=0.1), border="solid"))
    assert a != b


def test_merge_zero_is_the_paper_whatever_the_levels():
    s = _rooms_joined_by_an_arch(5, 5, 8)
    res = core.analyze(s, border="solid", merge=0)
    assert np.array_equal(res.labels, res.paper_labels)


def _tree_and_portals():
    """Leaves 1, 2, 3 in a row; steps join (1, 2) then (node 4, 3)."""
    s = np.ones((17, 7, 7), bool)
    s[1:16, 1:6, 1:6] = False
    lab = np.broadcast_to((np.digitize(np.arange(17), [6, 11]) + 1)[:, None, None], s.shape)
    lab = np.where(s, 0, lab).astype(np.int32)
    portals = core.extract_portals(lab)
    return lab, portals


def test_section_levels_never_fall_and_never_decrease_up_the_tree():
    lab, portals = _tree_and_portals()
    from core.analysis.constriction import leaf_boxes
    vol = np.array([0, 125, 125, 125, 250, 375])
    level = section_levels(np.array([1, 4]), np.array([2, 3]), np.array([0.3, 0.1]), vol,
                           leaf_boxes(lab, 3), portals)
    assert level[0] >= 0.3 and level[1] >= level[0]
    # the cut through a 5 x 5 corridor is as wide as its section: the ratio adds nothing
    assert level[0] == pytest.approx(0.3)


def test_sorting_the_steps_keeps_every_cut():
    rng = np.random.default_rng(3)
    n = 12
    left, right, nodes = [], [], list(range(1, n + 1))
    level = []
    for s in range(n - 1):  # random joins, levels non-decreasing from child to parent
        i, j = sorted(rng.choice(len(nodes), 2, replace=False))
        a, b = nodes[i], nodes[j]
        under = [level[x - n - 1] for x in (a, b) if x > n]
        level.append(max(under + [0.0]) + float(rng.random()) * 0.3)
        nodes = [x for k, x in enumerate(nodes) if k not in (i, j)] + [n + 1 + s]
        left.append(a)
        right.append(b)
    vol = rng.integers(1, 9, 2 * n)
    tree = RegionHierarchy(n, np.array(left), np.array(right), np.array(level), vol, vol)
    l2, r2, lev2, ro2, vol2 = in_level_order(n, tree.left, tree.right, tree.level, vol, vol)
    assert np.all(np.diff(lev2) >= 0)
    sorted_tree = RegionHierarchy(n, l2, r2, lev2, ro2, vol2)
    for t in np.linspace(0, 1, 21):
        assert np.array_equal(core.cut_hierarchy(tree, t), core.cut_hierarchy(sorted_tree, t))
