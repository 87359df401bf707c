"""Stability where the method can fail: closed gaps, shifted / rotated scenes,
leaking meshes and the forest-connectivity rule. Each failure mode is measured, not hidden."""

import math
import warnings

import numpy as np
import pytest

import core
from core.rays import routes
from core.scenes import samples
from core.scenes.synthetic import moved_grid

GAP = 1.0 * math.sin(math.radians(20))      # the ajar door's gap, metres


def analyse(scene, n, shift=(0, 0, 0), angle=0.0):
    """Voxelize ``scene`` moved by ``shift`` (voxels) and turned by ``angle`` degrees about z,
    on a grid fixed to the unmoved scene's bounds, so the move is a sub-voxel one."""
    grid, fwd, back = moved_grid(scene, n, shift, angle)
    return grid, core.analyze(grid), fwd, back


def passage_portal(scene, grid, res, fwd, back, passage):
    """Centroid (unmoved frame) and world area of the portal faces inside a passage box."""
    plo, phi = scene.passages[passage]
    corners = np.array([[x, y, z] for x in (plo[0], phi[0]) for y in (plo[1], phi[1]) for z in (plo[2], phi[2])])
    tc = fwd(corners)
    lo, hi = tc.min(0) - grid.voxel_size, tc.max(0) + grid.voxel_size
    cs, areas = [], []
    for p in res.portals:
        c, _, a = routes.portal_faces_world(p, grid)
        m = np.all((c > lo) & (c < hi), axis=1)
        if m.any():
            cs.append(c)
            areas.append(a)
    if not cs:
        return np.full(3, np.nan), 0.0
    c, a = np.concatenate(cs), np.concatenate(areas)
    return back((c * a[:, None]).sum(0) / a.sum()), float(a.sum())


# ------------------------------------------------------------------ a gap narrower than 2 voxels

def test_closed_door_warns_and_the_suggested_resolution_opens_it():
    s = samples.ajar_door()
    grid = core.voxelize(s.vertices, s.triangles, resolution=48, fill=True)   # gap ~1.4 voxels
    res = core.analyze(grid, merge=0)  # merged, the sealed back room has no portal at all
    with pytest.warns(core.PassageClosedWarning, match=r"Try resolution=(\d+)") as rec:
        assert not core.check_passage(res, s.points["back_room"], s.points["main_room"], gap_width=GAP)
    n = int(str(rec[0].message).rsplit("resolution=", 1)[1].rstrip("."))
    with pytest.raises(ValueError, match="finer grid"):
        core.sample_portal_rays(res, s.points["back_room"], 8, aim=s.points["main_room"])
    grid = core.voxelize(s.vertices, s.triangles, resolution=n, fill=True)
    res = core.analyze(grid)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert core.check_passage(res, s.points["back_room"], s.points["main_room"], gap_width=GAP)


def test_gap_of_two_voxels_or_more_stays_open():
    s = samples.ajar_door()
    for n in (70, 96):      # 2.0 and 2.8 voxels across the gap
        grid = core.voxelize(s.vertices, s.triangles, resolution=n, fill=True)
        res = core.analyze(grid)
        assert core.check_passage(res, s.points["back_room"], s.points["main_room"], warn=False)


# ------------------------------------------------------------------ sub-voxel shifts, small rotations

SHIFTS = [(0.25, 0, 0), (0, 0.5, 0), (0.5, 0.5, 0.5), (0.33, 0.1, 0.7)]
STABLE = [("ajar_door", "doorway", 112, "back_room", "main_room"),
          ("church", "chapel_arch", 136, "south_aisle", "chapel"),
          ("corridor", "exit_1", 124, "corridor", "hall")]


@pytest.mark.parametrize("name,passage,n,a,b", STABLE)
def test_sub_voxel_shifts_keep_the_major_portal(name, passage, n, a, b):
    s = samples.sample_scene(name)
    ref_c, ref_a = passage_portal(s, *_pass(s, n), passage)
    assert ref_a > 0
    for shift in SHIFTS:
        grid, res, fwd, back = analyse(s, n, shift=shift)
        c, area = passage_portal(s, grid, res, fwd, back, passage)
        assert np.linalg.norm(c - ref_c) <= 4 * grid.voxel_size, shift      # measured <= 3.7
        assert 0.5 <= area / ref_a <= 2.0, shift
        assert core.check_passage(res, fwd(s.points[a]), fwd(s.points[b]), warn=False)


def _pass(s, n):
    grid, res, fwd, back = analyse(s, n)
    return grid, res, fwd, back


@pytest.mark.parametrize("name,passage,n,a,b", STABLE[:2])
def test_small_rotations_keep_the_major_portal(name, passage, n, a, b):
    s = samples.sample_scene(name)
    ref_c, ref_a = passage_portal(s, *_pass(s, n), passage)
    for angle in (0.5, 1.0, 2.0):
        grid, res, fwd, back = analyse(s, n, angle=angle)
        c, area = passage_portal(s, grid, res, fwd, back, passage)
        assert np.linalg.norm(c - ref_c) <= 2 * grid.voxel_size, angle     # measured <= 1.1
        assert 0.5 <= area / ref_a <= 2.0, angle
        assert core.check_passage(res, fwd(s.points[a]), fwd(s.points[b]), warn=False)


@pytest.mark.xfail(strict=True, reason="known weakness: turning the 12 m corridor by 1 degree makes its "
                   "walls staircases; the opening ripples along it and the labeling runs a larger "
                   "portal through the middle exit (measured: centroid moves ~7 voxels, area x2.4)")
def test_small_rotation_of_the_corridor_keeps_its_middle_exit_portal():
    s = samples.corridor()
    ref_c, ref_a = passage_portal(s, *_pass(s, 124), "exit_2")
    grid, res, fwd, back = analyse(s, 124, angle=1.0)
    c, area = passage_portal(s, grid, res, fwd, back, "exit_2")
    assert np.linalg.norm(c - ref_c) <= 2 * grid.voxel_size and 0.5 <= area / ref_a <= 2.0


# ------------------------------------------------------------------ non-watertight meshes, leaks

def test_sealed_sample_scene_reports_no_leak():
    s = samples.ajar_door()
    grid = core.voxelize(s.vertices, s.triangles, resolution=64, fill=True)
    rep = core.leak_report(grid, {"back": s.points["back_room"], "main": s.points["main_room"]})
    assert rep["leaking"] == [] and rep["sealed"] == ["back", "main"]
    assert rep["outside_share"] < 0.3          # only the padding shell around the building (0.26)


def test_a_missing_ceiling_patch_is_reported_as_a_leak():
    s = samples.ajar_door()
    walls = s.parts[0]
    tris = walls.triangles
    # the ceiling slab is the second box of the shell: drop its two bottom (-z) triangles and
    # the matching top ones, leaving an open, non-watertight slab over both rooms
    keep = np.ones(len(tris), bool)
    keep[12:14] = False
    keep[14:16] = False
    v = np.concatenate([walls.vertices] + [p.vertices for p in s.parts[1:]])
    base = len(walls.vertices)
    t = np.concatenate([tris[keep]] + [p.triangles + base + sum(len(q.vertices) for q in s.parts[1:i])
                                       for i, p in enumerate(s.parts[1:], start=1)])
    grid = core.voxelize(v, t, resolution=64)
    rep = core.leak_report(grid, {"back": s.points["back_room"], "main": s.points["main_room"]})
    assert set(rep["leaking"]) == {"back", "main"}
    assert rep["outside_share"] > 0.5


def _shared_scene(name):
    from scenes import scene_path, skip_reason

    from core.scenes.obj import read_obj

    path = scene_path(name)
    if path is None:
        pytest.skip(skip_reason(name))
    v, t, _ = read_obj(path)
    return v, t


def test_open_real_mesh_leak_is_reported():
    v, t = _shared_scene("cornell_box")
    grid = core.voxelize(v, t, resolution=40)
    centre = (v.min(0) + v.max(0)) / 2
    rep = core.leak_report(grid, {"inside the box": centre})
    assert rep["leaking"] == ["inside the box"]       # the Cornell box has an open front


# ------------------------------------------------------------------ the forest-connectivity rule

def test_detached_forest_parts_are_reassigned_and_regions_stay_connected():
    import cc3d
    v, t = _shared_scene("oa_rpg3dm2")
    grid = core.voxelize(v, t, resolution=64)
    res = core.analyze(grid)
    assert res.stats["detached_parts"] > 0 and res.stats["reassigned_voxels"] > 0   # 3 parts, 20 voxels
    lab = res.labels
    for r in res.regions:
        if r.voxel_count > 1:
            assert cc3d.connected_components(lab == r.label, connectivity=6).max() == 1, r.label


def test_sample_scenes_need_no_reassignment_at_claim_resolutions():
    for name, n in (("ajar_door", 112), ("corridor", 124), ("church", 136)):
        s = samples.sample_scene(name)
        res = core.analyze(core.voxelize(s.vertices, s.triangles, resolution=n, fill=True).solid)
        assert res.stats["detached_parts"] == 0, name


# ------------------------------------------------------------------ long grids (found by the sweep)

def test_opening_never_exceeds_the_largest_distance_on_long_grids():
    """Found by the sweep: per-plane keys were shifted in 16 bits, so 32-bit keys (long axes,
    large balls) overflowed and Ω came out as 65535."""
    a = np.zeros((513, 8, 8), bool)
    a[0] = a[-1] = True
    d = core.chessboard_distance(a, border="empty")
    of = core.opening_forest(d)
    assert int(d.max()) == 256
    np.testing.assert_array_equal(of.opening[1:-1], 256)  # one ball of radius 256 covers the gap
