"""One check shared by the tests of threads and worker processes: two analysis results are the same."""

import numpy as np


def same_result(a, b):
    """Two analysis results are identical: every array (values and dtype), portal, region, count."""
    for name in ("distance", "opening", "parents", "region_roots", "labels"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype, name
        np.testing.assert_array_equal(x, y, err_msg=name)
    assert [p.regions for p in a.portals] == [p.regions for p in b.portals]
    for p, q in zip(a.portals, b.portals):
        np.testing.assert_array_equal(p.faces, q.faces)
    assert a.regions == b.regions
    for key in ("regions", "portals", "reassigned_voxels", "detached_parts"):
        assert a.stats[key] == b.stats[key]
