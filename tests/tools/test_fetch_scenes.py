"""The OpenArena maps fetched for the tests and benchmarks (tools/fetch_scenes.py)."""

import json

import numpy as np
import pytest

from tests.core.scenes import read_obj, scene_path, skip_reason
from tools import fetch_scenes


def test_a_patch_passes_through_its_corners_and_a_flat_one_stays_flat():
    u, v = np.meshgrid(np.arange(3.0), np.arange(3.0), indexing="ij")
    flat = np.stack([u, v, np.zeros_like(u)], -1)
    pts, tri = fetch_scenes._bezier(flat, level=4)
    assert pts.shape == (25, 3) and tri.shape == (32, 3) and np.all(pts[:, 2] == 0)
    assert np.allclose(pts[[0, 4, 20, 24], :2], [[0, 0], [0, 2], [2, 0], [2, 2]])
    bent = flat.copy()
    bent[1, 1, 2] = 4.0  # the middle control point lifted: the surface rises to a quarter of it
    pts, _ = fetch_scenes._bezier(bent, level=4)
    assert pts[12, 2] == pytest.approx(4.0 * 0.25) and pts[:, 2].max() == pytest.approx(1.0)
    a, b, c = (pts[tri[:, i]] for i in range(3))
    assert np.all(np.linalg.norm(np.cross(b - a, c - a), axis=1) > 0)  # no degenerate triangle


def test_the_author_names_lose_their_colour_codes():
    class Bsp:
        ENTITIES = [{"classname": "target_location", "message": "^1Red ^7Flag", "origin": "1 2 3"},
                    {"classname": "target_location", "origin": "0 0 0"},  # no name: left out
                    {"classname": "info_player_deathmatch", "origin": "4 5 6"}]
    assert fetch_scenes.locations(Bsp()) == [{"name": "Red Flag", "origin": [1.0, 2.0, 3.0]}]


@pytest.mark.parametrize("name", fetch_scenes.MAPS)
def test_a_fetched_map_is_a_mesh_with_named_places_inside_it(name):
    if scene_path(name) is None:
        pytest.skip(skip_reason(name))
    v, t = read_obj(scene_path(name))[:2]
    assert len(t) > 5000 and t.min() >= 0 and t.max() < len(v) and np.isfinite(v).all()
    with open(scene_path(name).with_name(f"{name}.locations.json")) as fh:
        places = json.load(fh)["locations"]
    assert len(places) >= 9
    lo, hi = v.min(0), v.max(0)
    for p in places:  # every named place lies within the map
        assert np.all(p["origin"] > lo) and np.all(p["origin"] < hi), p
