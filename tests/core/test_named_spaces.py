"""The named spaces of the real scenes (tests/data/spaces) and the paired score."""

import numpy as np
import pytest

from bench import regions, spaces
from tests.core.scenes import read_obj, scene_path, skip_reason


def test_the_paired_score_is_one_for_the_named_spaces_themselves():
    space = np.repeat(np.arange(1, 4), 10)
    assert spaces.paired_iou(space, space, 3) == 1.0
    assert spaces.paired_iou(space * 7, space, 3) == 1.0  # the region numbers do not matter


def test_merging_everything_and_splitting_everything_both_score_low():
    space = np.repeat(np.arange(1, 5), 10)  # four spaces of 10 voxels
    merged = spaces.paired_iou(np.ones_like(space), space, 4)
    assert merged == pytest.approx((10 / 40) / 4)  # one space gets the region, the others nothing
    split = spaces.paired_iou(np.arange(1, 41), space, 4)
    assert split == pytest.approx(1 / 10)  # each space keeps one voxel of its ten
    # completeness rewards the merge, and purity the split
    s = regions.score(np.ones_like(space)[:, None, None], np.full((40, 1, 1), 3), space[:, None, None], 4)
    assert s["completeness"] == 1.0 and s["paired"] == merged


def test_pairing_is_one_to_one_and_measured_inside_the_named_boxes():
    space = np.array([1] * 6 + [2] * 4 + [0] * 10)
    lab = np.array([5] * 10 + [5] * 10)  # both spaces in region 5, which also fills unnamed space
    # region 5 goes to space 1 (IoU 6/10 inside the boxes), space 2 is left without a region
    assert spaces.paired_iou(lab, space, 2) == pytest.approx((6 / 10) / 2)
    lab[6:10] = 8
    assert spaces.paired_iou(lab, space, 2) == 1.0  # the unnamed voxels do not count


def test_every_annotation_is_a_list_of_boxes():
    names = spaces.annotated_scenes()
    assert {"oa_rpg3dm2", "sponza_crytek_lowpoly"} <= set(names)
    for name in names:
        boxes = spaces.load_spaces(name)
        assert len(boxes) >= 5, name
        for k, (lo, hi) in boxes.items():
            assert lo.shape == hi.shape == (3,) and (hi > lo).all(), (name, k)


#: The fetched OpenArena maps (make setup, tools/fetch_scenes.py), annotated from their authors' names.
FETCHED = ["czest1dm", "mlca1", "oasago1", "am_underworks2"]


def test_a_space_of_several_boxes_is_painted_in_each_and_the_smaller_box_wins():
    from types import SimpleNamespace

    import core
    from core.scenes.parts import box as cube
    grid = core.voxelize(*cube((-0.1, -0.1, -0.1), (1.1, 1.1, 1.1)), resolution=20)
    box = lambda lo, hi: (np.array(lo, float), np.array(hi, float))  # noqa: E731
    scene = SimpleNamespace(areas={}, boxes={"hall": [box((0, 0, 0), (0.3, 1, 1)), box((0.7, 0, 0), (1, 1, 1))],
                                             "nook": [box((0.2, 0.2, 0.2), (0.4, 0.4, 0.4))]})
    space, names = regions.space_of(scene, grid, lambda p: p)
    assert names == ["nook", "hall"]
    pts = grid.to_world(np.indices(grid.shape).reshape(3, -1).T).reshape(grid.shape + (3,))
    x = pts[..., 0]
    inside = np.all((pts > 0) & (pts < 1), -1)
    nook = np.all((pts > 0.2) & (pts < 0.4), -1)
    assert np.all(space[nook] == 1)  # in both the nook's box and the hall's: the smaller wins
    assert np.all(space[inside & ~nook & ((x < 0.3) | (x > 0.7))] == 2)  # both of the hall's boxes
    assert np.all(space[inside & (x > 0.3) & (x < 0.7) & ~nook] == 0)


def test_the_fetched_maps_spaces_come_from_their_authors_names():
    from bench import locations
    assert set(FETCHED) <= set(spaces.annotated_scenes())
    assert locations.space_name("czest1dm", "Bridges (Upper)") == locations.space_name("czest1dm", "Bridges (Low)")
    assert locations.space_name("czest1dm", "Courtyard (Upper Balcony)") != "Courtyard"  # a floor divides them
    assert locations.space_name("mlca1", "Central (N Upper)") == "Central"
    assert locations.space_name("am_underworks2", "Outdoors <=> Sewer") == "Outdoors <=> Sewer"  # a passage
    for name in FETCHED:
        assert len(spaces.load_boxes(name)) >= 7, name


@pytest.mark.parametrize("name,resolution", [("oa_rpg3dm2", 96), ("sponza_crytek_lowpoly", 96)]
                         + [(n, 192) for n in FETCHED])
def test_the_named_spaces_lie_in_the_scenes_empty_space(name, resolution):
    """Each box is inside the scene's bounds, its centre in empty space, and all the boxes in
    one connected empty space (the building a person walks through)."""
    if scene_path(name) is None:
        pytest.skip(skip_reason(name))
    v, t = read_obj(scene_path(name))[:2]
    scene = spaces.real_scene(name, v, t)
    lo, hi = scene.bounds
    for k, (a, b) in scene.areas.items():
        assert (a >= lo).all() and (b <= hi).all(), k
    import cc3d

    from bench.named_spaces import prepare
    grid, solid, space, names = prepare(scene, resolution, (0, 0, 0))
    comp = cc3d.connected_components(~solid, connectivity=6)
    held = {int(np.bincount(comp[(space == i + 1) & ~solid]).argmax()) for i in range(len(names))}
    assert len(held) == 1 and 0 not in held
    for i, k in enumerate(names):  # most of each box is empty space of the building
        box = space == i + 1
        assert (~solid[box]).mean() > 0.6, k


def test_the_named_space_section_of_the_docs_is_replaced_not_repeated(tmp_path):
    from bench import named_spaces
    path = tmp_path / "regions.md"
    path.write_text("# Regions\n\nthe sample tables\n")
    named_spaces.write_block("## Named spaces\nfirst", str(path))
    named_spaces.write_block("## Named spaces\nsecond", str(path))
    text = path.read_text()
    assert text.startswith("# Regions\n\nthe sample tables\n") and text.count("## Named spaces") == 1
    assert "second" in text and "first" not in text
