"""One check shared by the tests of threads and worker processes: two analysis results are the same."""

import numpy as np


def same_result(a, b):
    """Two analysis results are identical: every array (values and dtype), portal (its faces,
    area, passage radius, centroid and normal), region, the hierarchy and the counts, for the
    returned (merged) regions and for the paper's."""
    for name in ("distance", "opening", "parents", "region_roots", "labels", "paper_labels", "leaf_roots"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype, name
        np.testing.assert_array_equal(x, y, err_msg=name)
    for kind in ("portals", "leaf_portals"):
        pa, pb = getattr(a, kind), getattr(b, kind)
        assert [p.regions for p in pa] == [p.regions for p in pb], kind
        for p, q in zip(pa, pb):
            np.testing.assert_array_equal(p.faces, q.faces)
            assert (p.area, p.passage_radius) == (q.area, q.passage_radius)
            np.testing.assert_array_equal(p.centroid, q.centroid)
            np.testing.assert_array_equal(p.normal, q.normal)
    assert a.regions == b.regions
    assert a.leaf_regions == b.leaf_regions
    for name in ("left", "right", "level", "root_opening", "voxel_count"):
        np.testing.assert_array_equal(getattr(a.hierarchy, name), getattr(b.hierarchy, name), err_msg=name)
    for key in ("regions", "portals", "paper_regions", "reassigned_voxels", "detached_parts"):
        assert a.stats[key] == b.stats[key]
