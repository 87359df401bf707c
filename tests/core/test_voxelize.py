"""core.voxelize / core.keep_reachable / core.budget: leak-freedom, the definition, a peer, real scenes, bad input."""

import math
import sys
import warnings

import cc3d
import numpy as np
import pytest
import trimesh

import core
from core import VoxelGrid, budget, keep_reachable, voxelize
from core.rays.triangles import RayScene, embree_available
from core.voxels.mesh import degenerate
from tests.core.scenes import read_obj, scene_path, skip_reason

# --- closed and thin test meshes; each comes with "surely inside" for points in its frame ---


def box():
    m = trimesh.creation.box(extents=(2.0, 1.4, 1.0))
    h = np.array([1.0, 0.7, 0.5]) * (1 - 1e-9)
    return np.asarray(m.vertices), np.asarray(m.faces), lambda p: (np.abs(p) < h).all(-1)


def sphere(sub=2):
    m = trimesh.creation.icosphere(subdivisions=sub)
    n = np.asarray(m.face_normals)
    r_in = float((n * np.asarray(m.triangles_center)).sum(1).min()) * (1 - 1e-9)  # inscribed ball
    return np.asarray(m.vertices), np.asarray(m.faces), lambda p: np.linalg.norm(p, axis=-1) < r_in


def torus():
    major, minor, sec = 1.0, 0.4, 32
    m = trimesh.creation.torus(major, minor, major_sections=sec, minor_sections=sec)
    inner = minor * math.cos(math.pi / sec) - major * (1 - math.cos(math.pi / sec)) - 1e-9

    def inside(p):
        ring = np.hypot(p[..., 0], p[..., 1]) - major
        return np.hypot(ring, p[..., 2]) < inner

    return np.asarray(m.vertices), np.asarray(m.faces), inside


def quad(a, b, c, d):
    return [a, b, c, d], [[0, 1, 2], [0, 2, 3]]


def room():
    """A 4 x 3 x 2.5 room of one-triangle-thick walls; the front wall has a doorway closed by
    a separate door quad (its own vertices, unwelded), like an imported model."""
    X, Y, Z = 4.0, 3.0, 2.5
    dx0, dx1, dz = 1.5, 2.3, 2.0
    parts = [
        quad((0, 0, 0), (X, 0, 0), (X, Y, 0), (0, Y, 0)),  # floor
        quad((0, 0, Z), (X, 0, Z), (X, Y, Z), (0, Y, Z)),  # ceiling
        quad((0, 0, 0), (0, Y, 0), (0, Y, Z), (0, 0, Z)),
        quad((X, 0, 0), (X, Y, 0), (X, Y, Z), (X, 0, Z)),
        quad((0, Y, 0), (X, Y, 0), (X, Y, Z), (0, Y, Z)),
        quad((0, 0, 0), (dx0, 0, 0), (dx0, 0, Z), (0, 0, Z)),  # front wall, left of the door
        quad((dx1, 0, 0), (X, 0, 0), (X, 0, Z), (dx1, 0, Z)),  # right of the door
        quad((dx0, 0, dz), (dx1, 0, dz), (dx1, 0, Z), (dx0, 0, Z)),  # above the door
        quad((dx0, 0, 0), (dx1, 0, 0), (dx1, 0, dz), (dx0, 0, dz)),  # the closed door
    ]
    v, t = [], []
    for pv, pt in parts:
        t += [[i + len(v) for i in tri] for tri in pt]
        v += pv
    centre = np.array([X, Y, Z]) / 2
    h = centre * (1 - 1e-9)
    return np.array(v, float) - centre, np.array(t), lambda p: (np.abs(p) < h).all(-1)


MESHES = {"box": box, "sphere": sphere, "torus": torus, "room": room}


def random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def outside_component(grid):
    """Bool grid: the empty voxels 6-connected to the grid's corner (outside the mesh)."""
    assert not grid.solid[0, 0, 0], "the padding corner must be empty"
    labels = cc3d.connected_components(~grid.solid, connectivity=6)
    return labels == labels[0, 0, 0]


def centres_in_mesh_frame(grid, rotation, offset):
    ijk = np.indices(grid.shape).reshape(3, -1).T
    return ((grid.to_world(ijk) - offset) @ rotation).reshape(grid.shape + (3,))  # inverse rotation


def random_case(rng, name, k):
    """A mesh under a random rotation, at a random resolution; every other case places it at a
    random sub-voxel offset in fixed bounds (with ``voxel_size``) instead of its own box."""
    v, t, inside = MESHES[name]()
    rotation = random_rotation(rng)
    res = int(rng.integers(6, 36))
    if k % 2 == 0:
        return v @ rotation.T, t, inside, rotation, np.zeros(3), dict(resolution=res)
    size = 4.0 / res
    offset = rng.uniform(-0.5, 0.5, 3) * size
    return (v @ rotation.T + offset, t, inside, rotation, offset,
            dict(voxel_size=size, bounds=[[-3.0] * 3, [3.0] * 3]))


# --- the leak test ---

@pytest.mark.parametrize("name", sorted(MESHES))
def test_no_leak_under_random_rotations_offsets_resolutions(name):
    """Flood empty space from outside: it must never reach a voxel whose centre is inside."""
    rng = np.random.default_rng(hash(name) % 2**32)
    interiors = 0
    for k in range(55):  # 4 meshes x 55 = 220 cases
        v, t, inside, rotation, offset, kw = random_case(rng, name, k)
        grid = voxelize(v, t, **kw)
        inner = inside(centres_in_mesh_frame(grid, rotation, offset))
        assert not (outside_component(grid) & inner).any(), f"leak in {name}, case {k}: {kw}"
        interiors += int((inner & ~grid.solid).sum())
    assert interiors > 1000  # there was empty inside to leak into


@pytest.mark.parametrize("name", ["box", "room"])
def test_no_leak_when_faces_edges_and_corners_sit_on_the_lattice(name):
    """Axis-aligned, with faces, edges and corners exactly on voxel centres and boundaries:
    the ties of the watertight test decide, and must still seal."""
    v, t, inside = MESHES[name]()
    for size in (0.5, 0.25, 0.1, 0.05):
        for shift in (0.0, 0.5):  # mesh planes on voxel boundaries, then on voxel centres
            grid = voxelize(v + shift * size, t, voxel_size=size, bounds=[[-3.0] * 3, [3.0] * 3])
            inner = inside(centres_in_mesh_frame(grid, np.eye(3), np.full(3, shift * size)))
            assert not (outside_component(grid) & inner).any(), (name, size, shift)


def test_leak_check_can_fail():
    """The same check on a sphere with a hole does find the leak."""
    v, t, inside = sphere(2)
    grid = voxelize(v, t[10:], resolution=24)
    inner = inside(centres_in_mesh_frame(grid, np.eye(3), np.zeros(3)))
    assert (outside_component(grid) & inner).any()


def test_one_triangle_thick_plane_separates_every_6_neighbour_pair():
    """A zero-thickness plane in any orientation: no two 6-adjacent empty voxels lie on opposite
    sides of it (the exact statement of 6-separation, checked pair by pair)."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        point = rng.uniform(-0.3, 0.3, 3)
        a = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        a /= np.linalg.norm(a)
        b = np.cross(n, a)
        v = point + 3 * np.array([a + b, -a + b, -a - b, a - b])  # larger than the bounds
        res = int(rng.integers(5, 24))
        grid = voxelize(v, [[0, 1, 2], [0, 2, 3]], voxel_size=2.0 / res, bounds=[[-1.0] * 3, [1.0] * 3])
        ijk = np.indices(grid.shape).reshape(3, -1).T
        side = ((grid.to_world(ijk) - point) @ n).reshape(grid.shape) > 0
        empty = ~grid.solid
        for axis in range(3):
            lo = [slice(None)] * 3
            hi = [slice(None)] * 3
            lo[axis], hi[axis] = slice(0, -1), slice(1, None)
            pair = empty[tuple(lo)] & empty[tuple(hi)]
            assert not (pair & (side[tuple(lo)] != side[tuple(hi)])).any()
        assert empty.any() and grid.solid.any()


# --- the definition, checked with the ray engine ---

@pytest.mark.parametrize("backend", ["numpy", pytest.param("embree", marks=pytest.mark.skipif(
    not embree_available(), reason="embreex does not import here"))])
def test_matches_definition_cast_with_ray_engine(backend):
    """A voxel is scene iff a segment through its centre along x, y or z (one voxel long) meets
    the mesh; computed independently with core.RayScene."""
    rng = np.random.default_rng(3)
    m = trimesh.creation.torus(1.0, 0.4, major_sections=16, minor_sections=12)
    v, t = np.asarray(m.vertices) @ random_rotation(rng).T, np.asarray(m.faces)
    grid = voxelize(v, t, resolution=12)
    scene = RayScene(v, t, backend=backend)
    ijk = np.indices(grid.shape).reshape(3, -1).T
    centre = grid.to_world(ijk)
    expect = np.zeros(len(ijk), bool)
    for axis in range(3):
        d = np.zeros_like(centre)
        d[:, axis] = 1
        expect |= scene.occluded(centre - d * grid.voxel_size / 2, d, tmax=grid.voxel_size)
    differ = int((expect != grid.solid.ravel()).sum())
    assert differ <= (0 if backend == "numpy" else 2), differ  # float32 may flip a grazing ray
    assert expect.sum() > 200


# --- the solid fill ---

@pytest.mark.parametrize("name", ["box", "sphere", "torus"])
def test_fill_is_exactly_the_enclosed_space_of_closed_meshes(name):
    rng = np.random.default_rng(11)
    for k in range(8):
        v, t, _, _, _, kw = random_case(rng, name, k)
        surface = voxelize(v, t, **kw)
        filled = voxelize(v, t, fill=True, **kw)
        enclosed = ~surface.solid & ~outside_component(surface)
        np.testing.assert_array_equal(filled.solid, surface.solid | enclosed)
        assert filled.filled_voxels == int(enclosed.sum())


# --- an independent voxelizer ---

def distance_to_triangles(points, tris):
    """Exact distance from each point to the nearest of the (m, 3, 3) triangles (brute force)."""
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    out = []
    for chunk in np.array_split(points, max(1, len(points) // 100)):
        p = chunk[:, None, :]
        h = ((p - a) * n).sum(-1)
        foot = p - h[..., None] * n
        inside = np.ones(h.shape, bool)
        for x, y in ((a, b), (b, c), (c, a)):
            inside &= (np.cross(y - x, foot - x) * n).sum(-1) >= 0
        best = np.where(inside, np.abs(h), np.inf)
        for x, y in ((a, b), (b, c), (c, a)):
            e = y - x
            t = np.clip(((p - x) * e).sum(-1) / (e * e).sum(-1), 0, 1)
            best = np.minimum(best, np.linalg.norm(p - (x + t[..., None] * e), axis=-1))
        out.append(best.min(1))
    return np.concatenate(out)


def test_compared_with_trimesh_voxelized():
    """trimesh's ``voxelized`` (subdivide, then mark the voxels holding vertices) at equal pitch.

    Documented relationship: every voxel of ours is within half a voxel of the surface (centre
    to surface), theirs within sqrt(3)/2; each of theirs is within one voxel (26-neighbour) of
    one of ours; ours seals the inside, theirs marks more voxels.
    """
    mesh = trimesh.creation.icosphere(subdivisions=3)
    mesh.apply_transform(trimesh.transformations.random_rotation_matrix(np.random.default_rng(5).random(3)))
    pitch = 2.0 / 22
    theirs = mesh.voxelized(pitch)
    # our grid aligned with theirs: their voxel centres sit on multiples of the pitch
    lo = (np.floor(mesh.bounds[0] / pitch) - 2.5) * pitch
    n = int(np.ceil((mesh.bounds[1] - lo).max() / pitch)) + 2
    ours = voxelize(mesh.vertices, mesh.faces, voxel_size=pitch, bounds=[lo, lo + n * pitch])
    their_ijk = ours.to_voxel(theirs.points + 1e-9)
    their = np.zeros(ours.shape, bool)
    their[tuple(their_ijk.T)] = True

    d_ours = distance_to_triangles(ours.to_world(np.argwhere(ours.solid)), mesh.triangles)
    d_theirs = distance_to_triangles(theirs.points, mesh.triangles)
    assert d_ours.max() <= pitch / 2 * (1 + 1e-6)
    assert d_theirs.max() <= pitch * math.sqrt(3) / 2 * (1 + 1e-6)

    assert (core.chessboard_distance(ours.solid)[their] <= 1).all()
    assert their.sum() > ours.solid.sum()  # theirs is thicker
    labels = cc3d.connected_components(~ours.solid, connectivity=6)
    assert labels.max() == 2  # inside and outside, sealed
    print(f"\nicosphere(3), pitch {pitch:.4f}: ours {ours.solid.sum()} voxels, trimesh {their.sum()}, "
          f"both {(ours.solid & their).sum()}, ours only {(ours.solid & ~their).sum()}, "
          f"trimesh only {(their & ~ours.solid).sum()}")


# --- real scenes ---

def load(name):
    path = scene_path(name)
    if path is None:
        pytest.skip(skip_reason(name))
    return read_obj(path)


def component_of(grid, labels, xyz):
    return labels[tuple(grid.to_voxel(xyz))]


@pytest.mark.parametrize("res", [64, 256])
def test_cornell_box_rooms_stay_separate(res):
    v, t, _ = load("cornell_box")
    grid = voxelize(v, t, resolution=res)
    assert grid.skipped_triangles == 0
    labels = cc3d.connected_components(~grid.solid, connectivity=6)
    room, tall_block = (0.0, 5.0, 0.0), (-2.6, 4.3, -2.5)
    outside = labels[0, 0, 0]
    assert component_of(grid, labels, room) == outside  # the front is open
    assert component_of(grid, labels, tall_block) not in (0, outside)  # six unwelded quads seal it
    # cut the open front off: the one-triangle-thick walls now close the room
    size = 11.0 / res
    closed = voxelize(v, t, voxel_size=size, bounds=[[-5.5, -0.5, -5.5], [5.5, 10.5, 4.9]])
    labels = cc3d.connected_components(~closed.solid, connectivity=6)
    beside, above, behind = (5.3, 5.0, 0.0), (0.0, 10.3, 0.0), (0.0, 5.0, -5.3)
    assert component_of(closed, labels, beside) == component_of(closed, labels, above) \
        == component_of(closed, labels, behind) != component_of(closed, labels, room)


@pytest.mark.parametrize("res", [64, 256])
def test_openarena_level_is_closed_by_its_sky(res):
    v, t, groups = load("oa_rpg3dm2")
    sky = [k for k, (name, _) in enumerate(groups) if "_SKY_" in name]
    assert sky == [0]
    first_non_sky = groups[1][1]
    hall = (-260.0, 328.0, 485.0)  # an upper hall of the level
    grid = voxelize(v, t, resolution=res)
    assert grid.skipped_triangles == 30
    labels = cc3d.connected_components(~grid.solid, connectivity=6)
    inside = component_of(grid, labels, hall)
    assert inside not in (0, labels[0, 0, 0])
    assert (labels == inside).sum() > 0.05 * grid.solid.size
    # seeded in the hall, everything else (outside the level, sealed gaps) costs nothing
    kept = keep_reachable(grid.solid, [grid.to_voxel(hall)])
    assert (~kept).sum() == (labels == inside).sum()
    # without the sky shell the level opens to the outside: the check can fail
    open_level = voxelize(v, t[first_non_sky:], resolution=res)
    labels = cc3d.connected_components(~open_level.solid, connectivity=6)
    assert component_of(open_level, labels, hall) == labels[0, 0, 0]


@pytest.mark.parametrize("res", [64, 256])
def test_sponza_courtyard_is_open_to_the_sky(res):
    v, t, _ = load("sponza_crytek_lowpoly")
    grid = voxelize(v, t, resolution=res)
    assert grid.skipped_triangles == 2  # two zero-area faces in the file: counted, not fatal
    labels = cc3d.connected_components(~grid.solid, connectivity=6)
    courtyard, sky = (0.0, 0.0, 1.0), (0.0, 0.0, 3.12 + grid.voxel_size / 2)
    assert component_of(grid, labels, courtyard) == component_of(grid, labels, sky) == labels[0, 0, 0]
    # capped at 2 m, below the roofline, the outer walls close the building: the courtyard
    # is then sealed from the space around it
    top = [v[:, 0].max() + 0.1, v[:, 1].max() + 0.1, 2.0]
    capped = voxelize(v, t, voxel_size=grid.voxel_size, bounds=[v.min(0) - 0.1, top])
    labels = cc3d.connected_components(~capped.solid, connectivity=6)
    assert component_of(capped, labels, courtyard) not in (0, labels[0, 0, 0])


# --- conventions ---

def test_to_world_and_to_voxel_conventions():
    grid = VoxelGrid(solid=np.zeros((4, 5, 6), bool), origin=np.array([1.0, -2.0, 0.5]), voxel_size=0.1)
    ijk = np.indices(grid.shape).reshape(3, -1).T
    np.testing.assert_array_equal(grid.to_voxel(grid.to_world(ijk)), ijk)
    np.testing.assert_allclose(grid.to_world([0, 0, 0]), [1.05, -1.95, 0.55])  # centres
    assert grid.to_voxel([1.0, -2.0, 0.5]).tolist() == [0, 0, 0]  # min corner belongs to voxel 0
    assert grid.to_voxel([0.99, -2.0, 0.5]).tolist() == [-1, 0, 0]  # not clipped
    assert grid.contains([[0, 0, 0], [4, 0, 0]]).tolist() == [True, False]
    np.testing.assert_allclose(grid.bounds, [[1.0, -2.0, 0.5], [1.4, -1.5, 1.1]])


def test_resolution_counts_voxels_along_the_longest_side_plus_padding():
    v, t, _ = box()  # 2 x 1.4 x 1
    g = voxelize(v, t, resolution=20)
    assert g.shape == (22, 16, 12) and g.voxel_size == pytest.approx(0.1)
    np.testing.assert_allclose(g.origin, [-1.1, -0.8, -0.6])
    g = voxelize(v, t, resolution=20, padding=0)
    assert g.shape == (20, 14, 10)
    g = voxelize(v, t, voxel_size=0.25, bounds=[[0, 0, 0], [1, 1, 1]])  # explicit bounds: no padding
    assert g.shape == (4, 4, 4) and g.origin.tolist() == [0, 0, 0]


@pytest.mark.parametrize("scale", [1e-3, 1e4])
def test_millimetre_and_ten_kilometre_scenes_give_the_same_grid(scale):
    v, t, _ = torus()
    v = v @ random_rotation(np.random.default_rng(2)).T
    ref = voxelize(v, t, resolution=30)
    g = voxelize(v * scale + 7 * scale, t, resolution=30)
    np.testing.assert_array_equal(g.solid, ref.solid)
    assert g.voxel_size == pytest.approx(ref.voxel_size * scale)


@pytest.mark.parametrize("scale", [1e-80, 1e-20, 1e20, 1e80, 1e200])
def test_zero_area_test_holds_at_any_scale_without_overflow(scale):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [3, 1e-7, 0]]) * scale + 5 * scale
    t = np.array([[0, 1, 2], [0, 1, 3], [0, 1, 4], [2, 2, 2]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow or underflow on the way
        assert degenerate(v, t).tolist() == [False, True, False, True]


def test_degenerate_triangles_are_skipped_and_counted():
    v, t, _ = sphere(2)
    ref = voxelize(v, t, resolution=20)
    bad = np.array([[0, 0, 1], [5, 5, 5], [3, 3, 7]])
    line = np.vstack([v, [[0, 0, 0], [0.5, 0.5, 0.5], [1, 1, 1]]])
    g = voxelize(line, np.vstack([t, bad, [[len(v), len(v) + 1, len(v) + 2]]]), resolution=20)
    assert g.skipped_triangles == 4
    np.testing.assert_array_equal(g.solid, ref.solid)


def test_flat_mesh_is_fine():
    v, t = quad((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0))
    g = voxelize(np.array(v, float), t, resolution=8)
    # the plane lies on the boundary between the two z layers: it belongs to the voxel whose
    # half-open cube holds it, as for to_voxel
    assert g.shape == (10, 10, 2) and g.solid[1:9, 1:9, 1].all() and g.solid.sum() == 64
    assert g.to_voxel([0.5, 0.5, 0.0])[2] == 1


def test_voxelizer_needs_no_embreex(monkeypatch):
    v, t, _ = torus()
    ref = voxelize(v, t, resolution=20, fill=True)
    monkeypatch.setitem(sys.modules, "embreex", None)  # import embreex now fails
    monkeypatch.setitem(sys.modules, "embreex.rtcore_scene", None)
    assert not embree_available()
    np.testing.assert_array_equal(voxelize(v, t, resolution=20, fill=True).solid, ref.solid)
    assert RayScene(v, t).backend == "numpy"


# --- bad input: refused in words ---

GOOD_V, GOOD_T, _ = box()


@pytest.mark.parametrize("vertices, triangles, kw, message", [
    (GOOD_V, np.zeros((0, 3), int), {}, "no triangles"),
    (np.zeros((3, 3)), [[0, 1, 2]], {}, "zero area"),
    ([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]], {}, "zero area"),
    (np.full((8, 3), np.nan), GOOD_T, {}, "NaN or infinite"),
    (np.vstack([np.full((7, 3), np.inf), [[0, 0, 0]]]), GOOD_T, {}, "NaN or infinite"),
    (GOOD_V, GOOD_T + 1, {}, "outside 0..7"),
    (GOOD_V, -GOOD_T, {}, "outside 0..7"),
    (GOOD_V[:, :2], GOOD_T, {}, r"\(n, 3\)"),
    (GOOD_V, GOOD_T[:, :2], {}, r"\(m, 3\)"),
    (GOOD_V, GOOD_T, {"resolution": None}, "exactly one of resolution"),
    (GOOD_V, GOOD_T, {"voxel_size": 0.1}, "exactly one of resolution"),
    (GOOD_V, GOOD_T, {"resolution": 0}, "resolution must be"),
    (GOOD_V, GOOD_T, {"resolution": 2.5}, "resolution must be"),
    (GOOD_V, GOOD_T, {"resolution": None, "voxel_size": -1}, "positive length"),
    (GOOD_V, GOOD_T, {"resolution": None, "voxel_size": np.nan}, "positive length"),
    (GOOD_V, GOOD_T, {"bounds": [[0, 0, 0], [1, 1, 0]]}, "flat or inverted along z"),
    (GOOD_V, GOOD_T, {"bounds": [[0, 0, 0], [1, 1]]}, "bounds must be"),
    (GOOD_V, GOOD_T, {"padding": -1}, "padding"),
    (GOOD_V + 1e7, GOOD_T, {"resolution": None, "voxel_size": 1e-9}, "precision"),
    (GOOD_V * 1e40, GOOD_T, {}, "outside what OpenPortals measures"),
    (GOOD_V * 1e-40, GOOD_T, {}, "outside what OpenPortals measures"),
])
def test_bad_input_is_refused_clearly(vertices, triangles, kw, message):
    kw = {"resolution": 10, **kw}
    with pytest.raises(ValueError, match=message):
        voxelize(vertices, triangles, **kw)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_triangles_with_a_non_finite_corner_are_skipped_and_counted(bad):
    """The one triangle policy: a NaN vertex loses its triangles, and the count says so."""
    v, t, _ = box()
    v = np.vstack([v, [[bad, 0, 0]]])
    t = np.vstack([t, [[0, 1, 8], [8, 2, 3]]])
    g = voxelize(v, t, resolution=10)
    assert (g.skipped_triangles, g.non_finite_triangles) == (2, 2)
    np.testing.assert_array_equal(g.solid, voxelize(v[:8], t[:-2], resolution=10).solid)
    assert core.RayScene(v, t, backend="numpy").skipped_triangles == 2


def test_over_budget_says_what_it_needs_and_what_fits():
    v, t, _ = box()
    cap = 1_000_000 * budget.bytes_per_voxel()
    with pytest.raises(ValueError, match=r"M voxels.*GB.*resolution=(\d+)") as err:
        voxelize(v, t, resolution=2000, max_bytes=cap)
    fits = int(err.value.args[0].split("resolution=")[-1].split()[0])
    assert math.prod(voxelize(v, t, resolution=fits, max_bytes=cap).shape) <= 1_000_000
    with pytest.raises(ValueError, match="budget"):
        voxelize(v, t, resolution=fits + 1, max_bytes=cap)
    with pytest.raises(ValueError, match="budget"):  # the default budget refuses 64 billion voxels
        voxelize(v, t, resolution=4000)
    with pytest.raises(ValueError, match="from 1 to 32767"):
        voxelize(v, t, resolution=40000)


def test_budget_covers_what_the_analysis_allocates():
    import tracemalloc

    from core.scenes.synthetic import two_rooms

    solid = two_rooms(96, height=96)
    tracemalloc.start()
    try:
        core.analyze(solid)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # what core.analyze(max_bytes=...) assumes for this grid: per voxel plus the fixed part
    # (at 96³ the chunked reductions' few MB weigh about 10 bytes a voxel)
    assert peak <= budget.analysis_bytes(solid.shape, core._runtime.threads.cpu_count())


def test_budget_helpers():
    assert core.estimate_bytes((10, 10, 10)) == 1000 * budget.bytes_per_voxel()
    assert budget.estimate_bytes((10, 10, 10), analysis=False) == 1000 * budget.VOXELIZE_BYTES_PER_VOXEL
    # a 0.8 m door in a 20 m building: at least 2 voxels across it
    res = core.suggest_resolution([20.0, 12.0, 6.0], 0.8)
    assert res == 50 and 20.0 / res <= 0.8 / 2
    capped = core.suggest_resolution([20.0, 12.0, 6.0], 0.01, max_bytes=2_000_000 * budget.bytes_per_voxel())
    assert math.prod(budget.grid_shape([20.0, 12.0, 6.0], 20.0 / capped, 1)) <= 2_000_000
    assert math.prod(budget.grid_shape([20.0, 12.0, 6.0], 20.0 / (capped + 1), 1)) > 2_000_000
    with pytest.raises(ValueError, match="narrowest opening"):
        core.suggest_resolution([1, 1, 1], 0)
    with pytest.raises(ValueError, match="extent"):
        core.suggest_resolution([1, 1], 0.1)


def test_suggested_resolution_keeps_the_opening_open():
    """Two rooms joined by a door exactly as wide as asked for stay joined at the suggested
    resolution, wherever the door falls on the lattice."""
    rng = np.random.default_rng(4)
    for _ in range(10):
        door = 0.7
        wall = []
        for lo, hi in [(-5.0, -door / 2), (door / 2, 5.0)]:  # a wall at x = 0, a door gap in y
            wall += [[0, lo, -5], [0, hi, -5], [0, hi, 5], [0, lo, 5]]
        v = np.array(wall, float) + [rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 0]
        t = [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]]
        extent = np.array([4.0, 10.0, 10.0])
        res = core.suggest_resolution(extent, door, padding=0)
        g = voxelize(v, t, resolution=res, bounds=[[-2, -5, -5], [2, 5, 5]])
        labels = cc3d.connected_components(~g.solid, connectivity=6)
        assert labels.max() == 1


# --- keep_reachable ---

def test_keep_reachable():
    s = np.zeros((7, 3, 3), bool)
    s[3] = True
    kept = keep_reachable(s, [[1, 1, 1]])
    assert kept[4:].all() and not kept[:3].any() and kept[3].all()
    assert not s[4:].any()  # the input is not changed
    assert not keep_reachable(s, [[1, 1, 1], [5, 0, 0]]).any(axis=(1, 2))[[0, 1, 2, 4, 5, 6]].any()
    with pytest.raises(ValueError, match="outside the"):
        keep_reachable(s, [[7, 0, 0]])
    with pytest.raises(ValueError, match="fall on scene voxels"):
        keep_reachable(s, [[3, 0, 0]])
    with pytest.raises(ValueError, match="integer voxel indices"):
        keep_reachable(s, [[1.5, 0, 0]])


def test_keep_reachable_drops_the_outside_of_a_closed_room():
    v, t, inside = room()
    g = voxelize(v, t, resolution=30)
    kept = keep_reachable(g.solid, g.to_voxel([[0.0, 0.0, 0.0]]))
    inner = inside(g.to_world(np.indices(g.shape).reshape(3, -1).T)).reshape(g.shape)
    assert (~kept <= inner).all() and (~kept).sum() > 0.5 * inner.sum()
