"""Basilicas (core/scenes/basilicas.py): a tall nave, low aisles behind arcades, a transept.

The aisles open onto the nave through every bay and onto the transept through their whole end,
under no lintel there: what sets them apart is the headroom. Measured on 10 random basilicas at
128-256 in steps of 32 (docs/regions.md, "Basilicas"): before the headroom step had a floor, two
of them (heights 1.62 and 1.69 times the aisles') joined their aisles to the nave at 160-192 and
at every resolution; with it, the aisles are regions of their own in every run. The transept
arms join the nave in 42 of the 50 runs: in one basilica (seed 5) both arms are regions of their
own at every resolution, and in another (seed 8) an arm splits off at 128, 192 and 224 only (the
strict xfail below).
"""

import numpy as np
import pytest

import core
from core.scenes import basilicas

RESOLUTIONS = (128, 160, 192, 224, 256)


def _partition(scene, resolution):
    """The named spaces grouped by the region holding each: a frozenset of frozensets."""
    res = core.extract(scene.vertices, scene.triangles, core.Settings(resolution=resolution)).analysis
    groups = {}
    for name, p in scene.spaces.items():
        groups.setdefault(res.region_at(p), set()).add(name)
    assert 0 not in groups  # every named point lies in a region
    return frozenset(frozenset(g) for g in groups.values())


def test_a_basilica_is_closed_and_one_space():
    import cc3d
    b = basilicas.basilica()
    assert set(b.spaces) == {"nave", "north_aisle", "south_aisle", "north_transept", "south_transept", "chancel"}
    grid = core.voxelize(b.vertices, b.triangles, resolution=128)
    comp = cc3d.connected_components(~grid.solid, connectivity=6)
    held = {int(comp[tuple(grid.to_voxel(p))]) for p in b.spaces.values()}
    assert len(held) == 1 and 0 not in held and comp[0, 0, 0] not in held


@pytest.mark.parametrize("seed", range(6))
def test_the_aisles_are_regions_apart_from_the_nave_at_every_resolution(seed):
    scene = basilicas.random_basilica(np.random.default_rng(seed))
    for resolution in RESOLUTIONS:
        part = _partition(scene, resolution)
        aisles = [g for g in part if g & {"north_aisle", "south_aisle"}]
        assert sorted(map(sorted, aisles)) == [["north_aisle"], ["south_aisle"]], (resolution, part)


@pytest.mark.xfail(strict=True, reason="a transept arm splits off the nave at 128, 192 and 224 only: its ball-ratio "
                   "level to the aisle (0.357 at 192) is under the one to the crossing (0.417), so it joins the aisle "
                   "first and the headroom raises that step afterwards; docs/regions.md, 'Basilicas'")
def test_the_partition_of_a_basilica_is_the_same_at_every_resolution():
    scene = basilicas.random_basilica(np.random.default_rng(8))
    assert len({_partition(scene, r) for r in RESOLUTIONS}) == 1
