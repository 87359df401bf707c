"""bench/regions.py's measures on hand-made labelings whose scores are known by counting."""

import numpy as np

from bench import regions


def _two_rooms():
    space = np.zeros((20, 6, 6), np.int8)
    space[:12] = 1
    space[12:] = 2
    distance = np.full(space.shape, 3)
    return space, distance


def test_the_named_spaces_as_regions_score_perfectly():
    space, distance = _two_rooms()
    s = regions.score(space.astype(np.int32), distance, space, 2)
    assert s == dict(completeness=1.0, purity=1.0, separated=1.0, paired=1.0, dust=0.0, regions=2)


def test_one_region_for_two_rooms_is_impure_and_a_split_room_incomplete():
    space, distance = _two_rooms()
    s = regions.score(np.ones(space.shape, np.int32), distance, space, 2)
    assert s["purity"] == 12 / 20 and s["separated"] == 0.0 and s["completeness"] == 1.0
    lab = space.astype(np.int32)
    lab[:3] = 3  # a quarter of the first room is its own region
    s = regions.score(lab, distance, space, 2)
    assert s["completeness"] == 9 / 12 and s["purity"] == 1.0 and s["regions"] == 3


def test_dust_is_the_volume_in_regions_under_a_thousandth():
    space = np.ones((40, 40, 40), np.int8)
    lab = np.ones(space.shape, np.int32)
    lab[0, 0, :30] = 2  # 30 voxels of 64,000: under 0.1 %
    s = regions.score(lab, np.full(space.shape, 3), space, 1)
    assert s["dust"] == 30 / 64000 and s["regions"] == 2


def test_every_sample_scene_is_scored_and_declares_its_named_spaces():
    from core.scenes import SAMPLE_NAMES
    scenes = regions.scenes()
    assert set(scenes) == set(SAMPLE_NAMES) >= {"daylit", "ajar_door_to_sky", "house"}
    for name, scene in scenes.items():
        assert len(scene.areas) >= 2, name
        assert regions.narrowest(scene) == scene.narrowest_passage > 0, name
        assert regions.resolutions(scene, (64, 96, 128, 192, 256, 384, 512)), name


def test_the_daylit_rooms_and_the_outside_are_the_merged_regions():
    """The sky-lit sample: its two rooms are complete and pure, and the air the grid's border
    cuts around the building is one region (the outside), not a slab per side."""
    import core
    scene = regions.scenes()["daylit"]
    grid, solid, back = regions.prepare(scene, 96)
    space, names = regions.space_of(scene, grid, back)
    res = core.analyze(solid)
    s = regions.score(res.labels, res.distance, space, len(names))
    assert s["completeness"] >= 0.95 and s["purity"] >= 0.95 and s["dust"] <= 0.01
    assert s["regions"] <= 4                        # outside, main room, back room (under the table)
    border = np.unique(np.concatenate([np.take(res.labels, i, a).ravel() for a in range(3) for i in (0, -1)]))
    assert len(np.setdiff1d(border, [0])) == 1
