"""The Merge slider re-cuts the hierarchy: ``Extraction.with_merge`` against a full recompute."""

import numpy as np
import pytest

import core
from core.scenes import sample_scene


@pytest.fixture(scope="module")
def ajar():
    scene = sample_scene("ajar_door")
    settings = core.Settings(resolution=48)
    return scene.vertices, scene.triangles, settings, core.extract(scene.vertices, scene.triangles, settings)


def _same(a, b):
    assert np.array_equal(a.labels, b.labels)
    assert [p.regions for p in a.portals] == [p.regions for p in b.portals]
    for p, q in zip(a.portals, b.portals):
        assert np.array_equal(p.faces, q.faces) and p.area == q.area and p.passage_radius == q.passage_radius
        assert np.allclose(p.centroid, q.centroid) and np.allclose(p.normal, q.normal)
    assert [(r.label, r.voxel_count, r.root_opening, r.neighbours) for r in a.regions] == \
        [(r.label, r.voxel_count, r.root_opening, r.neighbours) for r in b.regions]
    for x, y in ((a.overlay_polygons, b.overlay_polygons), (a.portal_ngons, b.portal_ngons)):
        for k in x.__dataclass_fields__:
            assert np.array_equal(getattr(x, k), getattr(y, k)), k
    for k in ("regions", "portals", "portal_faces", "merge", "sealed", "overlay_polygons", "portal_polygons"):
        assert a.stats[k] == b.stats[k], k


@pytest.mark.parametrize("merge", [0.0, 0.2, 0.45, 0.7, 1.0])
def test_a_recut_equals_a_full_recompute(ajar, merge):
    v, t, settings, ex = ajar
    _same(ex.with_merge(merge), core.extract(v, t, settings.replace(merge=merge)))


def test_recuts_chain_and_come_back(ajar):
    v, t, settings, ex = ajar
    there = ex.with_merge(0).with_merge(0.8)
    _same(there, core.extract(v, t, settings.replace(merge=0.8)))
    _same(there.with_merge(settings.merge), ex)
    assert there.settings.merge == 0.8 and "recut" in there.stats["seconds"]
    assert there.with_merge(0).stats["regions"] == ex.stats["paper_regions"]


def test_the_overlay_faces_show_the_region_of_the_level_they_face(ajar):
    _, _, _, ex = ajar
    for merge in (0.0, 0.45, 1.0):
        cut = ex.with_merge(merge)
        op, grid = cut.overlay_polygons, cut.grid
        step = np.zeros((len(op), 3))
        step[np.arange(len(op)), op.axis] = op.normal * 0.5 * grid.voxel_size
        ijk = np.floor((op.corners.mean(axis=1) + step - grid.origin) / grid.voxel_size).astype(int)
        assert np.array_equal(cut.labels[tuple(ijk.T)], op.group)  # the empty voxel each faces


def test_the_cached_ngons_are_the_portals_ngons(ajar):
    """Traced together, traced portal by portal or read from the cache: the same polygons."""
    from core.io.ngons import portal_ngons
    _, _, _, ex = ajar
    for merge in (0.0, 0.45):
        cut = ex.with_merge(merge)
        mine, batch = cut.portal_ngons, portal_ngons(cut.analysis)

        def polygons(ng):
            at = np.concatenate([[0], np.cumsum(ng.sizes)])
            return sorted((int(g), round(float(a), 9), tuple(np.round(ng.vertices[at[i]:at[i + 1]], 9).ravel()))
                          for i, (g, a) in enumerate(zip(ng.group, ng.area)))
        assert polygons(mine) == polygons(batch)
