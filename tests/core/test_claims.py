"""The paper's claims (Section 4, Figs. 5-9) on the sample scenes, as seeded thresholds.

Each case runs bench/claims.py's :func:`run_case` (voxelize, analyze, sample, trace against the
real triangles) at the report's resolution with 128 rays, seed 0. Thresholds leave room for
the seed; docs/sampling.md has the measured tables.
"""

import numpy as np

from bench import claims
from core.rays import routes

CASES = {c.scene + ":" + c.origin: c for c in claims.CASES}


def rows(key):
    return {r["strategy"]: r for r in claims.run_case(CASES[key], rays=128, seed=0)}


def test_ajar_door_back_room_is_one_region_behind_a_door_portal():
    case = CASES["ajar_door:back_room"]
    s, grid, res, _, _ = claims.prepare(case.scene, case.resolution)
    lo, hi = s.areas["back_room"]
    ijk = np.argwhere(~grid.solid)
    centres = grid.to_world(ijk)
    inside = np.all((centres > lo) & (centres < hi), axis=1)
    lab = res.labels[tuple(ijk[inside].T)]
    share = np.bincount(lab).max() / len(lab)
    assert share > 0.9                                   # one large region (Fig. 5)
    back = res.region_at(s.points["back_room"])
    main = res.region_at(s.points["main_room"])
    assert back != main
    # every portal on the way from the back room to the main room is at the door
    plo, phi = s.passages["doorway"]
    pad = 2 * grid.voxel_size
    path = routes.route(res, back, main)
    for a, b in zip(path, path[1:]):
        p = next(p for p in res.portals if p.regions == (min(a, b), max(a, b)))
        c, _, _ = routes.portal_faces_world(p, grid)
        assert np.all((c > plo - pad) & (c < phi + pad)), (a, b)


def test_ajar_door_portal_rays_reach_the_main_room():
    r = rows("ajar_door:back_room")
    assert r["portal"]["exit"] == 1.0
    assert r["portal"]["reach"] >= 0.6                   # paper: all 128; measured ~0.75-0.85
    assert r["local"]["reach"] <= 0.05


def test_under_the_table_portal_rays_leave_local_rays_hit_the_table():
    r = rows("ajar_door:under_table")
    assert r["portal"]["exit"] >= 0.9                    # paper: all
    assert r["local"]["exit"] <= 0.5 and r["local"]["hit_first"] >= 0.5


def test_corridor_portal_rays_leave_local_rays_rarely_do():
    r = rows("corridor:corridor")
    assert r["portal"]["exit"] >= 0.9 and r["local"]["exit"] <= 0.1
    # reaching the hall itself is harder: the first portal is on the corridor side of the exit
    assert r["portal"]["reach"] >= 0.2 and r["local"]["reach"] <= 0.05     # measured 0.27-0.35
    assert r["portal hop 2"]["reach"] >= 0.45                              # measured 0.56-0.62


def test_church_portal_toward_the_aisle_reaches_it():
    r = rows("church:nave")
    assert r["portal"]["reach"] >= 0.6 and r["portal hop 2"]["reach"] >= 0.9   # measured 0.75-0.80, 0.98
    assert r["local"]["reach"] <= 0.2


def test_church_portal_toward_the_chapel_reaches_it():
    r = rows("church:south_aisle")
    assert r["portal"]["reach"] >= 0.9
    assert r["local"]["reach"] <= 0.05


def test_concave_region_hides_the_door_portal():
    """The paper's limitation, measured: behind the door leaf no portal point is visible."""
    r = rows("ajar_door:back_room_behind_door")
    assert r["portal"]["exit"] <= 0.1
    assert r["portal+visibility"]["rays"] == 0 and "visible" in r["portal+visibility"]["error"]


def test_through_sampling_reaches_the_target_room_on_merged_regions():
    """Targets: ajar door back room -> main room >= 0.95 and corridor -> hall >= 0.80 on the
    default merged regions, rays aimed through what the origin sees through (bench/claims.py
    --reach: 0.95-1.00 at every open resolution 64-512); 'auto' falls short of the door's goal."""
    for (scene, origin, target), resolution, goal in ((claims.REACH_CASES[0], 96, 0.95),
                                                      (claims.REACH_CASES[1], 64, 0.80)):
        through = claims.target_reach(scene, origin, target, resolution, "through", seeds=(0, 1))
        assert min(r["box"] for r in through) >= goal, (scene, through)
    auto = claims.target_reach(*claims.REACH_CASES[0], 96, "auto", seeds=(0, 1))
    assert max(r["box"] for r in auto) < 0.9                            # measured 0.73-0.85


def test_reach_is_measured_only_where_the_narrowest_passage_stays_open():
    assert claims.open_resolutions("ajar_door", (48, 64, 96, 512)) == [96, 512]   # gap 0.34 m
    assert claims.open_resolutions("corridor", (32, 64)) == [64]
