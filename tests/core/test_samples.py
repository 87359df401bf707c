"""core.scenes.samples: the sample scenes are closed, non-overlapping boxes with the stated layout."""

import itertools

import numpy as np
import pytest

from core.scenes import samples


def _closed(tris):
    """Every undirected edge used exactly twice, once in each direction (closed and oriented)."""
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    fwd = {tuple(x) for x in e.tolist()}
    return len(fwd) == len(e) and all((b, a) in fwd for a, b in fwd)


@pytest.mark.parametrize("name", samples.SAMPLE_NAMES)
def test_parts_are_closed_and_points_are_inside(name):
    s = samples.sample_scene(name)
    assert s.vertices.shape[1] == 3 and s.triangles.max() < len(s.vertices)
    for p in s.parts:
        assert _closed(p.triangles), p.name
    lo, hi = s.bounds
    for key, pt in {**s.points, "light": s.light, "camera": s.camera}.items():
        assert np.all(pt > lo) and np.all(pt < hi), key


@pytest.mark.parametrize("name", samples.SAMPLE_NAMES)
def test_boxes_do_not_overlap(name):
    s = samples.sample_scene(name)
    tris = s.triangles
    v = s.vertices
    boxes = [(v[i:i + 8].min(0), v[i:i + 8].max(0)) for i in range(0, len(v), 8)]
    for a, b in itertools.combinations(boxes, 2):
        assert not np.all(np.minimum(a[1], b[1]) - np.maximum(a[0], b[0]) > 1e-9)
    assert len(tris) == 12 * len(boxes)


def test_ajar_door_bounds_give_the_papers_grid():
    lo, hi = samples.ajar_door().bounds
    assert tuple(np.round((hi - lo) / 0.1).astype(int)) == (72, 118, 28)


def test_parameters_rebuild_the_scene():
    s = samples.corridor(exit_width=0.8)
    t = samples.corridor(**s.params)
    np.testing.assert_array_equal(s.vertices, t.vertices)
    with pytest.raises(ValueError, match="unknown sample"):
        samples.sample_scene("sponza")
