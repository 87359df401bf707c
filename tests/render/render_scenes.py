"""Small scenes shared by the render tests (Mitsuba set up by the caller)."""

from __future__ import annotations

import functools

import numpy as np

import core
from core.render import scene as osc
from core.scenes.samples import box, sample_scene


@functools.lru_cache(maxsize=None)
def ajar():
    """The ajar-door sample, its extraction at 64 voxels (the door gap: about ten faces)."""
    s = sample_scene("ajar_door", table=False)
    return s, core.extract(s.vertices, s.triangles, core.Settings(resolution=64))


def ajar_dict(size=(16, 12), spp=8, integrator=None):
    s, _ = ajar()
    return osc.sample_dict(s, power=400.0, size=size, spp=spp, integrator=integrator)


def two_rooms():
    """Two 2 x 2 x 2 rooms joined by a 0.5 m hole: the boxes of their walls, (v, t)."""
    t = 0.2
    slabs = [((-t, -t, -t), (4.2 + t, 2 + t, 0)), ((-t, -t, 2), (4.2 + t, 2 + t, 2 + t)),
             ((-t, -t, 0), (4.2 + t, 0, 2)), ((-t, 2, 0), (4.2 + t, 2 + t, 2)),
             ((-t, 0, 0), (0, 2, 2)), ((4.2, 0, 0), (4.2 + t, 2, 2)),
             ((2.0, 0, 0), (2.2, 0.75, 2)), ((2.0, 1.25, 0), (2.2, 2, 2)),
             ((2.0, 0.75, 0), (2.2, 1.25, 0.75)), ((2.0, 0.75, 1.25), (2.2, 1.25, 2))]
    vs, ts, base = [], [], 0
    for lo, hi in slabs:
        v, tri = box(np.array(lo, float), np.array(hi, float))
        vs.append(v)
        ts.append(tri + base)
        base += len(v)
    return np.concatenate(vs), np.concatenate(ts)
