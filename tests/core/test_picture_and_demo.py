import json

import numpy as np

import core
from core.io.picture import label_slice, read_png, region_colours, write_png


def test_png_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (7, 5, 3), dtype=np.uint8)
    write_png(tmp_path / "a.png", img)
    np.testing.assert_array_equal(read_png(tmp_path / "a.png"), img)


def test_region_colours_are_distinct():
    c = region_colours(40)
    assert c.shape == (41, 3) and len({tuple(x) for x in c}) == 41


def test_label_slice_draws_portals_between_regions():
    s = np.zeros((13, 9, 9), bool)
    s[6] = True
    s[6, 4, 4] = False  # a one-voxel door between two rooms
    res = core.analyze(s, border="solid", merge=0)
    assert res.portals
    img = label_slice(res.labels, 2, 4, res.portals, scale=4)
    assert img.shape == (52, 36, 3)
    assert (img == 255).all(axis=2).any()  # portal faces are drawn
    bare = label_slice(res.labels, 2, 4, (), scale=4)
    assert not (bare == 255).all(axis=2).any()


def test_core_demo_writes_results_and_a_picture(tmp_path):
    from tools import core_demo as demo

    s = demo.run(tmp_path)
    data = json.loads((tmp_path / "analysis.json").read_text())
    assert data["shape"] == [72, 118, 28] and len(data["regions"]) == len(s["regions"]) >= 2
    assert data["portals"] and all(p["area"] > 0 for p in data["portals"])
    img = read_png(tmp_path / "labels_slice.png")
    assert img.shape[2] == 3 and len(np.unique(img.reshape(-1, 3), axis=0)) >= 3
