"""Light portals (core/lights/portals.py): one rectangle per opening to the world, fitted to it.

Two kinds of check: on voxel rooms built hole by hole (the oracle: the hole's voxels, known by
construction), and on the daylit sample scenes against the generator's exact rectangles.
"""

import doctest

import numpy as np
import pytest

import core
import core.lights.portals
from core.lights.portals import LightPortals, light_portals_of_labels
from core.scenes import daylit as sd


def _room(rng, n_holes=2, wall=2, divider=False):
    """A closed voxel box (walls ``wall`` thick, one voxel of air around it) with holes.

    Returns (solid, holes): each hole is (axis, side, lo (3,), hi (3,)) in voxel indices,
    side -1 for the wall at the low end of ``axis``, +1 for the high end.
    """
    shape = tuple(int(x) for x in rng.integers(22, 34, 3))
    solid = np.zeros(shape, bool)
    lo, hi = np.ones(3, int), np.array(shape) - 1          # the building spans [lo, hi)
    solid[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = True
    solid[lo[0] + wall:hi[0] - wall, lo[1] + wall:hi[1] - wall, lo[2] + wall:hi[2] - wall] = False
    holes, used = [], set()
    while len(holes) < n_holes:
        axis, side = int(rng.integers(0, 2)), int(rng.choice([-1, 1]))   # side walls, not floor/ceiling
        if (axis, side) in used:
            continue
        used.add((axis, side))
        a_lo = lo[axis] if side < 0 else hi[axis] - wall
        h_lo, h_hi = np.empty(3, int), np.empty(3, int)
        h_lo[axis], h_hi[axis] = a_lo, a_lo + wall
        for b in range(3):
            if b != axis:
                room_lo, room_hi = lo[b] + wall, hi[b] - wall
                size = int(rng.integers(3, (room_hi - room_lo) // 2))
                start = int(rng.integers(room_lo + 1, room_hi - size))
                h_lo[b], h_hi[b] = start, start + size
        solid[h_lo[0]:h_hi[0], h_lo[1]:h_hi[1], h_lo[2]:h_hi[2]] = False
        holes.append((axis, side, h_lo, h_hi))
    return solid, holes


def _match(rects, axis, lo, hi, normal_sign, vs=1.0, origin=(0.0, 0.0, 0.0)):
    """The rectangles within one voxel of the box [lo, hi) on every lateral side."""
    out = []
    for r in rects:
        if r.axis != axis or np.sign(r.normal[axis]) != normal_sign:
            continue
        ext = np.abs(r.u) + np.abs(r.v)
        ok = all(abs((r.centre[b] - ext[b]) - (origin[b] + vs * lo[b])) <= vs + 1e-9 and
                 abs((r.centre[b] + ext[b]) - (origin[b] + vs * hi[b])) <= vs + 1e-9
                 for b in range(3) if b != axis)
        ok &= origin[axis] + vs * lo[axis] - vs <= r.centre[axis] <= origin[axis] + vs * hi[axis] + vs
        out.append(r) if ok else None
    return out


@pytest.mark.parametrize("seed", range(12))
def test_one_rectangle_per_hole_in_voxel_rooms(seed):
    rng = np.random.default_rng(seed)
    solid, holes = _room(rng, n_holes=int(rng.integers(1, 4)))
    res = core.analyze(solid, border="empty", merge=0)
    lp = light_portals_of_labels(res.labels, solid, res.portals, np.zeros(3), 1.0)
    assert len(lp.exterior) == len(holes)
    for axis, side, lo, hi in holes:
        found = _match(lp.exterior, axis, lo, hi, -side)   # normal into the room: away from its wall
        assert len(found) == 1, (axis, side, lo, hi, lp.exterior)
        # on the wall's inner face, within a voxel
        inner = hi[axis] if side < 0 else lo[axis]
        assert abs(found[0].centre[axis] - inner) <= 1.0
        assert found[0].portals, "each opening groups the portals that found it"


def test_world_units_and_explicit_exterior():
    rng = np.random.default_rng(3)
    solid, holes = _room(rng, n_holes=2)
    res = core.analyze(solid, border="empty", merge=0)
    origin, vs = np.array([-2.0, 5.0, 0.25]), 0.05
    lp = light_portals_of_labels(res.labels, solid, res.portals, origin, vs)
    outside = np.ones(solid.shape, bool)
    outside[1:-1, 1:-1, 1:-1] = False   # the air around the building, given explicitly
    lp2 = light_portals_of_labels(res.labels, solid, res.portals, origin, vs, exterior=outside)
    for axis, side, lo, hi in holes:
        assert len(_match(lp.exterior, axis, lo, hi, -side, vs, origin)) == 1
        assert len(_match(lp2.exterior, axis, lo, hi, -side, vs, origin)) == 1


def test_a_closed_room_has_no_opening_and_a_doorway_between_rooms_is_interior():
    rng = np.random.default_rng(5)
    solid, _ = _room(rng, n_holes=0)
    res = core.analyze(solid, border="empty", merge=0)
    assert light_portals_of_labels(res.labels, solid, res.portals, np.zeros(3), 1.0).exterior == ()
    # a dividing wall with a doorway, no hole to the world
    mid = solid.shape[0] // 2
    solid[mid:mid + 2, 3:-3, 3:-3] = True
    solid[mid:mid + 2, 8:13, 3:14] = False
    res = core.analyze(solid, border="empty", merge=0)
    lp = light_portals_of_labels(res.labels, solid, res.portals, np.zeros(3), 1.0)
    assert lp.exterior == ()
    assert len(_match(lp.interior, 0, (mid, 8, 3), (mid + 2, 13, 14), 1)) == 1


@pytest.fixture(scope="module", params=[(n, r) for n in sd.DAYLIT_NAMES for r in (64, 96, 128, 192)],
                ids=lambda p: f"{p[0]}-{p[1]}")
def daylit(request):
    name, resolution = request.param
    sample = sd.daylit_scene(name)
    grid = core.voxelize(sample.vertices, sample.triangles, resolution=resolution)
    res = core.analyze(grid, border="empty")
    return sample, grid, res, core.light_portals(res)


def _fits(rect, truth, vs):
    centre, normal, u, v = truth
    if not np.allclose(rect.normal, normal):
        return False
    lo_t, hi_t = centre - np.abs(u) - np.abs(v), centre + np.abs(u) + np.abs(v)
    ext = np.abs(rect.u) + np.abs(rect.v)
    return (np.all(np.abs(rect.centre - centre) <= vs) and np.all(np.abs(rect.centre - ext - lo_t) <= vs)
            and np.all(np.abs(rect.centre + ext - hi_t) <= vs))


def test_sample_windows_and_doors_match_the_generator(daylit):
    sample, grid, res, lp = daylit
    vs = grid.voxel_size
    assert isinstance(lp, LightPortals)
    names = sd.EXTERIOR[sample.name]
    assert len(lp.exterior) == len(names), [(r.centre, r.size) for r in lp.exterior]
    for name in names:
        truth = sd.passage_rectangle(sample, name)
        assert sum(_fits(r, truth, vs) for r in lp.exterior) == 1, (name, truth, lp.exterior)
        # the normal points into the room: a step along it from the centre is in a room's box
        r = next(r for r in lp.exterior if _fits(r, truth, vs))
        probe = r.centre + 0.3 * r.normal
        assert any(np.all(probe > a) and np.all(probe < b) for a, b in sample.areas.values())


def test_interior_doors_are_not_openings_to_the_world(daylit):
    sample, grid, res, lp = daylit
    vs = grid.voxel_size
    assert len(lp.interior) == len(sd.INTERIOR[sample.name]), lp.interior   # not the table's legs
    for name in sd.INTERIOR[sample.name]:
        c, n, u, v = sd.passage_rectangle(sample, name)
        axis = int(np.flatnonzero(n)[0])
        near = [r for r in lp.exterior if r.axis == axis and np.all(np.abs(r.centre - c) <= 0.5)]
        assert near == [], (name, near)
        # ... but an interior opening through it: inside the doorway within a voxel (the leaf of a
        # door ajar may narrow it to the gap beside the leaf)
        lateral = [b for b in range(3) if b != axis]
        half = (np.abs(u) + np.abs(v))[lateral]
        assert any(r.axis == axis and np.all(np.abs(r.centre - c)[lateral] + (np.abs(r.u) + np.abs(r.v))[lateral]
                                              <= half + vs) for r in lp.interior), (name, lp.interior)


def test_min_size_skips_the_small_window():
    sample = sd.daylit()
    grid = core.voxelize(sample.vertices, sample.triangles, resolution=128)
    res = core.analyze(grid, border="empty")
    every = core.light_portals(res)
    _, _, u, v = sd.passage_rectangle(sample, "window_small")
    assert 2 * min(np.linalg.norm(u), np.linalg.norm(v)) < 0.7 < 2 * max(np.linalg.norm(u), np.linalg.norm(v))
    fewer = core.light_portals(res, min_size=0.7)  # the small window is 0.8 x 0.6 m
    assert len(fewer.exterior) == len(every.exterior) - 1
    assert fewer.skipped > every.skipped
    assert all(min(r.size) >= 0.7 for r in fewer.exterior)


@pytest.mark.parametrize("kw, words", [
    (dict(labels=np.zeros((3, 3, 3), int)), "same shape"),
    (dict(voxel_size=0.0), "voxel size"),
    (dict(min_size=-1.0), "min_size"),
    (dict(exterior=[99]), "exterior region labels"),
    (dict(origin=(0, 0)), "origin"),
])
def test_bad_input_is_refused_in_words(kw, words):
    solid, _ = _room(np.random.default_rng(0), n_holes=1)
    res = core.analyze(solid, border="empty", merge=0)
    args = dict(labels=res.labels, solid=solid, portals=res.portals, origin=np.zeros(3), voxel_size=1.0)
    args.update(kw)
    pos = [args.pop(k) for k in ("labels", "solid", "portals", "origin", "voxel_size")]
    with pytest.raises(ValueError, match=words):
        light_portals_of_labels(*pos, **args)


def test_docstring_example_runs():
    result = doctest.testmod(core.lights.portals)
    assert result.attempted > 0 and result.failed == 0


def test_exterior_given_as_region_labels_is_the_default_for_padding_air():
    solid, holes = _room(np.random.default_rng(8), n_holes=2)
    res = core.analyze(solid, border="empty", merge=0)
    default = light_portals_of_labels(res.labels, solid, res.portals, np.zeros(3), 1.0)
    given = light_portals_of_labels(res.labels, solid, res.portals, np.zeros(3), 1.0, exterior=default.exterior_labels)
    assert [r.centre.tolist() for r in given.exterior] == [r.centre.tolist() for r in default.exterior]
    assert len(given.exterior) == len(holes)


def test_a_shaft_open_to_the_sky_gets_its_portal_at_the_mouth():
    solid = np.zeros((24, 24, 34), bool)
    solid[1:23, 1:23, 1:20] = True
    solid[3:21, 3:21, 3:18] = False            # the room; its ceiling is z = 18..19
    solid[7:15, 7:15, 20:30] = True            # a chimney on the roof ...
    solid[9:13, 9:13, 18:30] = False           # ... and its 4 x 4 shaft, 12 voxels deep
    res = core.analyze(solid, border="empty", merge=0)
    lp = light_portals_of_labels(res.labels, solid, res.portals, np.zeros(3), 1.0)
    assert len(lp.exterior) == 1
    r = lp.exterior[0]
    assert r.axis == 2 and r.normal[2] == -1.0              # facing down, into the room
    assert abs(r.centre[2] - 30) <= 1.0                      # at the mouth, not the foot (18)
    assert len(_match(lp.exterior, 2, (9, 9, 29), (13, 13, 30), -1)) == 1
