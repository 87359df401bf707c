"""One portal per wall (core/lights/merge.py): the daylit room's two south windows under one rectangle."""

import doctest

import numpy as np
import pytest

import core
import core.lights.merge as merge
from core.scenes import daylit as sd


def test_the_south_walls_windows_merge_and_the_others_stay():
    s = sd.daylit()
    lp = core.extract_light_portals(s.vertices, s.triangles)
    out = merge.merged_by_wall(lp)
    assert len(lp.exterior) == 4 and len(out.exterior) == 3
    south = [r for r in out.exterior if np.allclose(r.normal, [0, 1, 0])]
    assert len(south) == 1
    r = south[0]
    lo, hi = r.centre - np.abs(r.u) - np.abs(r.v), r.centre + np.abs(r.u) + np.abs(r.v)
    for name in ("window_large", "window_small"):            # it covers both windows, in their plane
        c, n, u, v = sd.passage_rectangle(s, name)
        half = np.abs(u) + np.abs(v)
        assert np.all(lo <= c - half + 1e-3) and np.all(c + half <= hi + 1e-3) and abs((r.centre - c) @ n) < 1e-3
    assert np.allclose(hi - lo, [3.6, 0.0, 1.2], atol=0.02)
    rest = lambda rs: sorted(tuple(np.round(x.centre, 6)) for x in rs if not np.allclose(x.normal, [0, 1, 0]))
    assert rest(out.exterior) == rest(lp.exterior)
    assert set(r.portals) == {p for x in lp.exterior if np.allclose(x.normal, [0, 1, 0]) for p in x.portals}


def test_the_doctest_runs_and_bad_tolerances_are_refused():
    assert doctest.testmod(merge).failed == 0
    with pytest.raises(ValueError, match="plane"):
        merge.merged_by_wall(core.LightPortals(()), plane=-1)
