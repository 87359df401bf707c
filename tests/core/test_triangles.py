"""core.rays.triangles: the two engines agree, misses and degenerate triangles, bad input."""

import numpy as np
import pytest

import core
from core.rays.triangles import RayScene, embree_available

needs_embree = pytest.mark.skipif(not embree_available(), reason="embreex does not import here")


def random_soup(rng, m=60):
    """m random triangles in the unit cube (overlapping, every orientation)."""
    v = rng.uniform(-1, 1, size=(m * 3, 3))
    return v, np.arange(m * 3).reshape(m, 3)


def sphere(sub=2):
    import trimesh
    s = trimesh.creation.icosphere(subdivisions=sub)
    return np.asarray(s.vertices), np.asarray(s.faces)


def random_rays(rng, n):
    return rng.uniform(-2, 2, size=(n, 3)), rng.normal(size=(n, 3))


def test_exported():
    assert core.RayScene is RayScene and core.RayHits is not None


def test_numpy_hits_known_triangle():
    scene = RayScene([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], backend="numpy")
    hit = scene.first_hit([[0.25, 0.25, 3.0], [0.25, 0.25, -1.0], [2, 2, 1]], [[0, 0, -5], [0, 0, 1], [0, 0, -1]])
    assert hit.distance.tolist() == [3.0, 1.0, np.inf]
    assert hit.triangle.tolist() == [0, 0, -1]
    np.testing.assert_allclose(hit.point[:2], [[0.25, 0.25, 0], [0.25, 0.25, 0]])
    assert np.isinf(hit.point[2]).all()


def test_numpy_first_hit_is_nearest_against_brute_force():
    rng = np.random.default_rng(1)
    v, t = random_soup(rng, 30)
    scene = RayScene(v, t, backend="numpy")
    o, d = random_rays(rng, 200)
    hit = scene.first_hit(o, d)
    for k in range(0, 200, 7):  # each triangle alone: the nearest of the singles is the first hit
        singles = [RayScene(v, t[[j]], backend="numpy").first_hit(o[[k]], d[[k]]).distance[0] for j in range(len(t))]
        assert hit.distance[k] == min(singles)
        if np.isfinite(hit.distance[k]):
            assert hit.triangle[k] == int(np.argmin(singles))


@needs_embree
@pytest.mark.parametrize("seed", range(4))
def test_engines_agree(seed):
    rng = np.random.default_rng(seed)
    v, t = sphere(2) if seed % 2 else random_soup(rng)
    v = v * 10.0 ** rng.uniform(-3, 4) + rng.uniform(-1e3, 1e3, 3)  # millimetres to kilometres
    lo, hi = v.min(0), v.max(0)
    o = lo + (hi - lo) * rng.uniform(-1, 2, size=(3000, 3))  # around and inside the mesh
    d = lo + (hi - lo) * rng.uniform(0, 1, size=(3000, 3)) - o  # aimed into its box
    a = RayScene(v, t, backend="numpy").first_hit(o, d)
    b = RayScene(v, t, backend="embree").first_hit(o, d)
    assert a.hit.sum() > 100
    # float32 can flip a ray that grazes an edge: allow a handful, never a systematic difference
    differ = a.hit != b.hit
    assert differ.sum() <= 3
    both = a.hit & b.hit
    size = np.ptp(v, axis=0).max()
    np.testing.assert_allclose(b.distance[both], a.distance[both], atol=1e-5 * size, rtol=1e-5)
    # the triangle may differ only where two triangles are (almost) equally near
    other = both & (a.triangle != b.triangle)
    assert other.sum() <= max(3, both.sum() // 200)


@pytest.mark.parametrize("backend", ["numpy", pytest.param("embree", marks=needs_embree)])
def test_tmax_and_misses(backend):
    v, t = sphere(1)
    scene = RayScene(v, t, backend=backend)
    o = np.array([[0, 0, 5.0], [0, 0, 5.0], [10, 10, 10]])
    d = np.array([[0, 0, -1.0], [0, 0, -1.0], [1, 0, 0]])
    hit = scene.first_hit(o, d, tmax=[3.0, 4.5, np.inf])
    assert hit.triangle[0] == -1 and np.isinf(hit.distance[0])
    assert hit.triangle[1] >= 0 and 3.9 < hit.distance[1] < 4.1
    assert hit.triangle[2] == -1
    assert scene.occluded(o, d, tmax=[3.0, 4.5, 1.0]).tolist() == [False, True, False]


@pytest.mark.parametrize("backend", ["numpy", pytest.param("embree", marks=needs_embree)])
def test_degenerate_triangles_ignored_and_indices_kept(backend):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [0, 0, 1]], float)
    t = np.array([[0, 1, 3], [0, 0, 2], [0, 1, 2], [4, 4, 4]])  # three zero-area, one good at index 2
    scene = RayScene(v, t, backend=backend)
    assert scene.skipped_triangles == 3
    hit = scene.first_hit([[0.2, 0.2, 1], [0.5, 0, 1]], [[0, 0, -1], [0, 0, -1]])
    assert hit.triangle[0] == 2  # the caller's index, not the engine's
    assert hit.triangle[1] in (-1, 2)  # on the edge of the good one; never the sliver


def test_backend_choice():
    v, t = sphere(0)
    assert RayScene(v, t).backend == ("embree" if embree_available() else "numpy")
    assert RayScene(v, t, backend="numpy").backend == "numpy"
    with pytest.raises(ValueError, match="backend must be one of"):
        RayScene(v, t, backend="optix")


@pytest.mark.parametrize("vertices, triangles, message", [
    (np.zeros((3, 2)), [[0, 1, 2]], r"\(n, 3\)"),
    (np.zeros((3, 3)), [[0, 1]], r"\(m, 3\)"),
    (np.zeros((3, 3)), np.zeros((0, 3), int), "no triangles"),
    (np.zeros((3, 3)), [[0, 1, 3]], "outside 0..2"),
    ([[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], [[0, 1, 2]], "NaN or infinite"),
    ([[0, 0, 0], [1, 1, 1], [2, 2, 2]], [[0, 1, 2]], "zero area"),
])
def test_bad_mesh(vertices, triangles, message):
    with pytest.raises(ValueError, match=message):
        RayScene(vertices, triangles, backend="numpy")


def test_bad_rays():
    v, t = sphere(0)
    scene = RayScene(v, t, backend="numpy")
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        scene.first_hit(np.zeros(3), np.ones(3))
    with pytest.raises(ValueError, match="shape"):
        scene.first_hit(np.zeros((2, 3)), np.ones((3, 3)))
    with pytest.raises(ValueError, match="finite"):
        scene.first_hit([[np.nan, 0, 0]], [[1, 0, 0]])
    with pytest.raises(ValueError, match="zero length"):
        scene.first_hit([[0, 0, 0]], [[0, 0, 0]])
    with pytest.raises(ValueError, match="tmax"):
        scene.first_hit([[0, 0, 0]], [[1, 0, 0]], tmax=-1)
    assert scene.first_hit(np.zeros((0, 3)), np.zeros((0, 3))).distance.shape == (0,)
